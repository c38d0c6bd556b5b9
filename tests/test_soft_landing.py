"""A lowering foot slows down just above where it expects the ground (``landing_band``), so
it touches down softly.

At the lift's speed a foot meets the ground with the servos' lag and a tick of descent still
to go: in MuJoCo the landing leg then throws the body up by about 3 mm, the feet of the
landing tripod slide back while they carry little load, and the walk falls short of what the
odometry believes (docs/controller.md, "A soft touch-down").
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from freegait.controller import ControllerConfig, FreeGaitController
from freegait.controller.footholds import FootholdSearch
from freegait.controller.odometry import Odometry
from freegait.controller.swing import Swing, SwingLimits, SwingPhase, advance
from freegait.errors import ConfigError
from freegait.log import EpisodeLog
from freegait.robot import builtin_robot
from slow_walk import slow_walk

ROBOT = builtin_robot("hexapod")
WS = ROBOT.workspaces
REFS = ROBOT.references_in_body
VERTICAL = 0.35  # [m/s]
SLOW = 0.1  # [m/s]
BAND = 0.006  # [m]
LIMITS = SwingLimits(
    swing_time=0.4, vertical_speed=VERTICAL, horizontal_speed=0.3,
    bottom_z=WS.centre[:, 2] - WS.z_below, top_z=WS.centre[:, 2] + WS.z_above,
    reference_z=REFS[:, 2], landing_band=BAND, landing_speed=SLOW,
)
DT = 0.0005


def _lowering(limits: SwingLimits) -> Swing:
    """A swing of L1 that has just begun to lower onto its target."""
    search = FootholdSearch(ControllerConfig(), REFS, WS, limits.top_z, Odometry())
    swing = search.start_swing(0, REFS[0].copy(), REFS[0] + np.array([0.03, 0.0, 0.0]))
    while swing.phase is not SwingPhase.LOWER:
        advance(swing, 0, DT, limits)
    return swing


def _descent(limits: SwingLimits) -> tuple[np.ndarray, np.ndarray]:
    """Heights [m] of the foot, relative to its target's, and its speeds [m/s] downwards,
    tick by tick until the ground refuses it at the workspace's bottom."""
    swing = _lowering(limits)
    heights, speeds = [], []
    target_z = float(swing.target[2])
    for _ in range(100_000):
        before = float(swing.foot[2])
        refused = advance(swing, 0, DT, limits)
        heights.append(before - target_z)
        speeds.append((before - float(swing.foot[2])) / DT)
        if refused:
            return np.array(heights), np.array(speeds)
    raise AssertionError("the descent did not end")


def test_the_foot_lowers_slowly_only_just_above_its_target_height() -> None:
    heights, speeds = _descent(LIMITS)
    # Leave out the ticks onto and at the bottom, and the ticks at the band's edges.
    clear = (np.abs(heights - BAND) > VERTICAL * DT) & (np.abs(heights) > VERTICAL * DT)
    clear[-2:] = False
    inside = clear & (heights > 0.0) & (heights < BAND)
    outside = clear & ((heights > BAND) | (heights < 0.0))
    assert inside.sum() > 10 and outside.sum() > 10
    # Above the band, and below the target's height (into a hole, down a step), at the
    # lift's speed; inside at the landing speed.
    np.testing.assert_allclose(speeds[outside], VERTICAL, rtol=1e-9)
    np.testing.assert_allclose(speeds[inside], SLOW, rtol=1e-9)
    # The band takes its height at the landing speed, to a tick.
    slow = (heights > 0.0) & (heights < BAND)
    assert slow.sum() == pytest.approx(BAND / (SLOW * DT), abs=1.0)


def test_no_band_lowers_at_the_lift_speed_throughout() -> None:
    _, speeds = _descent(replace(LIMITS, landing_band=0.0))
    moving = speeds[:-2]  # the tick onto the bottom and the tick standing there
    np.testing.assert_allclose(moving, VERTICAL, rtol=1e-9)


def test_the_soft_landing_costs_the_band_at_the_slower_speed() -> None:
    soft, _ = _descent(LIMITS)
    hard, _ = _descent(replace(LIMITS, landing_band=0.0))
    extra = (len(soft) - len(hard)) * DT
    assert extra == pytest.approx(BAND * (1 / SLOW - 1 / VERTICAL), abs=2 * DT)
    assert LIMITS.landing_time == pytest.approx(BAND * (1 / SLOW - 1 / VERTICAL), rel=1e-12)
    assert LIMITS.duration == pytest.approx(0.4 + LIMITS.landing_time, rel=1e-12)


def test_the_controller_lands_at_its_share_of_the_lift_speed() -> None:
    cfg = ControllerConfig(landing_band=0.004, landing_speed_factor=0.3)
    limits = FreeGaitController(ROBOT, cfg)._limits
    assert limits.landing_band == 0.004
    assert limits.landing_speed == pytest.approx(0.3 * limits.vertical_speed, rel=1e-12)


@pytest.mark.parametrize(
    ("name", "bad"),
    [("landing_band", -0.001), ("landing_band", float("nan")),
     ("landing_speed_factor", 0.0), ("landing_speed_factor", 1.5),
     ("landing_speed_factor", -0.2)],
)
def test_bad_landing_settings_are_refused(name: str, bad: float) -> None:
    with pytest.raises(ConfigError, match=rf"controller\.{name}"):
        ControllerConfig(**{name: bad})


def _slow_walk(sim: str, landing_band: float) -> EpisodeLog:
    """5 s straight on flat ground at 0.1 m/s."""
    return slow_walk(sim, f"landing_band = {landing_band}")


def _rise_after_touchdowns(log) -> float:
    """Mean rise [m] of the body over the 60 ms after each touch-down (after the first
    second) above its height the tick before."""
    t, z = log.time, log.body_xyz[:, 2]
    rises = []
    for e in log.events:
        if e["kind"] != "touchdown" or e["time"] < 1.0:
            continue
        k = int(np.searchsorted(t, e["time"] - 1e-6))
        if k + 6 < len(t):
            rises.append(float(z[k:k + 7].max() - z[k - 1]))
    assert len(rises) > 20
    return float(np.mean(rises))


def test_in_mujoco_a_soft_landing_neither_throws_the_body_nor_loses_the_walk() -> None:
    pytest.importorskip("mujoco")
    soft, hard = _slow_walk("mujoco", 0.005), _slow_walk("mujoco", 0.0)
    exact = _slow_walk("kinematic", 0.005)
    walked = {name: float(log.body_xyz[-1, 0] - log.body_xyz[0, 0])
              for name, log in (("soft", soft), ("hard", hard), ("exact", exact))}
    # A hard landing throws the body up by about 3 mm at every touch-down, a soft one by
    # less than half a millimetre.
    assert _rise_after_touchdowns(hard) > 0.002
    assert _rise_after_touchdowns(soft) < 0.001
    # And the walk keeps what the odometry believes (the kinematic walk) to within 5 %.
    assert walked["soft"] > 0.95 * walked["exact"], walked
    assert walked["hard"] < walked["soft"] - 0.01, walked
