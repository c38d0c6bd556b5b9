"""A landing foot's target takes the servos' lag that the supporting feet show
(``landing_lag``).

In stance every servo lags its moving target by about the same planar rigid offset. A foot
that lands and is held where its encoders put it carries none, so the body falls back by
that offset while the new supports' servos take it up, at every touch-down, and walks short
of what the odometry believes (docs/controller.md, "A landing foot joins the lag (an option)").
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from freegait.controller import ControllerConfig
from freegait.controller.controller import MAX_LAG_M, _landing_target
from freegait.errors import ConfigError
from freegait.geometry import fit_planar_rigid
from slow_walk import slow_walk


def _rot(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


@pytest.mark.parametrize("seed", range(5))
def test_the_planar_fit_recovers_a_rigid_motion(seed: int) -> None:
    rng = np.random.default_rng(seed)
    source = rng.uniform(-0.3, 0.3, size=(int(rng.integers(2, 7)), 2))
    angle, shift = float(rng.uniform(-3.0, 3.0)), rng.uniform(-0.1, 0.1, size=2)
    target = source @ _rot(angle).T + shift
    got_angle, got_shift = fit_planar_rigid(source, target)
    assert got_angle == pytest.approx(angle, abs=1e-12)
    np.testing.assert_allclose(got_shift, shift, atol=1e-12)


def test_the_planar_fit_is_the_least_squares_one() -> None:
    # Noisy points: no small change of the fitted motion lowers the squared residual.
    rng = np.random.default_rng(7)
    source = rng.uniform(-0.3, 0.3, size=(6, 2))
    target = source @ _rot(0.2).T + [0.01, -0.02] + rng.normal(0.0, 0.003, size=(6, 2))
    angle, shift = fit_planar_rigid(source, target)

    def cost(a: float, t: np.ndarray) -> float:
        return float(np.sum((source @ _rot(a).T + t - target) ** 2))

    best = cost(angle, shift)
    for da, dt in [(1e-4, (0, 0)), (-1e-4, (0, 0)), (0, (1e-4, 0)), (0, (0, -1e-4))]:
        assert cost(angle + da, shift + np.array(dt)) > best


def test_a_landing_target_is_the_sensed_foot_in_the_commanded_frame() -> None:
    sensed = np.array([0.20, 0.15, -0.10])
    angle, shift = 0.004, np.array([0.003, -0.001])
    target = _landing_target(sensed, (angle, shift))
    # Mapped back by the lag, the target is where the foot is sensed; its height is kept.
    np.testing.assert_allclose(_rot(angle) @ target[:2] + shift, sensed[:2], atol=1e-15)
    assert target[2] == sensed[2]
    # No lag: exactly the sensed foot (the kinematic simulator's case).
    np.testing.assert_array_equal(_landing_target(sensed, (0.0, np.zeros(2))), sensed)


def test_a_lag_too_large_to_be_lag_is_not_applied() -> None:
    sensed = np.array([0.20, 0.15, -0.10])
    too_far = np.array([MAX_LAG_M + 0.001, 0.0])
    np.testing.assert_array_equal(_landing_target(sensed, (0.0, too_far)), sensed)


def test_landing_lag_must_be_a_boolean() -> None:
    with pytest.raises(ConfigError, match=r"controller\.landing_lag"):
        ControllerConfig(landing_lag=1)  # type: ignore[arg-type]


def _slow_walk(sim: str, landing_lag: bool) -> float:
    """Metres walked in 5 s straight on flat ground at 0.1 m/s."""
    xyz = slow_walk(sim, f"landing_lag = {str(landing_lag).lower()}").body_xyz
    return float(xyz[-1, 0] - xyz[0, 0])


def test_in_mujoco_the_slow_walk_keeps_what_the_odometry_believes() -> None:
    pytest.importorskip("mujoco")
    exact = _slow_walk("kinematic", True)
    # The kinematic simulator has no lag (its encoders read the targets back, to rounding):
    # the rule changes nothing there.
    assert _slow_walk("kinematic", False) == pytest.approx(exact, abs=1e-9)
    joined, held = _slow_walk("mujoco", True), _slow_walk("mujoco", False)
    assert joined > 0.985 * exact, (joined, exact)
    assert held < joined - 0.01, (held, joined)
