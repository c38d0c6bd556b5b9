"""Caution: the body's progress rate falls with recent refusals and recovers on bearing ground."""

from __future__ import annotations

import math

import numpy as np
import pytest

from freegait.command import DrivingCommand
from freegait.controller import ControllerConfig, FreeGaitController, Observation, Sensors
from freegait.controller.caution import Caution
from freegait.errors import ConfigError
from freegait.robot import builtin_robot

ROBOT = builtin_robot("hexapod")


def test_off_by_default_and_when_the_time_constant_is_zero() -> None:
    assert ControllerConfig().caution_time == 0.0
    off = Caution(0.0, 0.5)
    assert [off.update(0.01, n) for n in (0, 3, 9)] == [1.0, 1.0, 1.0]


def test_share_follows_the_decayed_refusal_count_in_closed_form() -> None:
    tau, dt = 3.0, 0.01
    caution = Caution(tau, 0.1)
    assert caution.update(dt, 0) == 1.0
    assert caution.update(dt, 1) == pytest.approx(0.5)  # one refusal halves the rate
    share = 0.0
    for _ in range(300):  # 3 s of ground that bears
        share = caution.update(dt, 1)
    assert caution.count == pytest.approx(math.exp(-3.0 / tau), rel=1e-9)
    assert share == pytest.approx(1.0 / (1.0 + math.exp(-1.0)), rel=1e-9)
    # Three more refusals at once: r = e^-1 + 3.
    assert caution.update(0.0, 4) == pytest.approx(1.0 / (4.0 + math.exp(-1.0)))


def test_the_share_never_falls_below_the_floor_and_reset_forgets() -> None:
    caution = Caution(3.0, 0.5)
    assert caution.update(0.01, 5) == 0.5
    caution.reset()
    assert caution.count == 0.0
    assert caution.update(0.01, 0) == 1.0


def test_a_cautious_start_counts_ground_not_yet_felt_as_refusals() -> None:
    tau, dt = 3.0, 0.01
    caution = Caution(tau, 0.1, start=0.25)
    assert caution.count == pytest.approx(3.0)  # 1 / 0.25 - 1
    share = caution.update(dt, 0)
    assert share == pytest.approx(1.0 / (1.0 + 3.0 * math.exp(-dt / tau)), rel=1e-12)
    for _ in range(599):  # 6 s in all of ground that bears: the body earns its speed
        share = caution.update(dt, 0)
    assert share == pytest.approx(1.0 / (1.0 + 3.0 * math.exp(-2.0)), rel=1e-9)
    # A refusal adds to what is left of the start's count.
    assert caution.update(0.0, 1) == pytest.approx(1.0 / (2.0 + 3.0 * math.exp(-2.0)))
    caution.reset()  # a new walk starts cautious again
    assert caution.count == pytest.approx(3.0)
    # Off, the start changes nothing; the floor still bounds it.
    assert Caution(0.0, 0.5, start=0.25).update(dt, 0) == 1.0
    assert Caution(tau, 0.5, start=0.25).update(dt, 0) == 0.5


def test_the_body_starts_slow_where_caution_starts_the_walk_cautious() -> None:
    base = ControllerConfig(speed=0.2)
    rate = base.speed * 0.01
    plain, _ = _body_steps(base, 100)
    careful, _ = _body_steps(ControllerConfig(speed=0.2, caution_time=3.0, caution_floor=0.2,
                                              caution_start=0.25), 100)
    assert max(plain[:50]) > 0.6 * rate
    # Ground not yet felt counts as three refusals, decaying over 3 s: tick k (at
    # t = (k + 1) dt) moves the body at most that share of the rate, and it does use it.
    bound = [rate / (1.0 + 3.0 * math.exp(-(k + 1) * 0.01 / 3.0)) for k in range(100)]
    assert all(c <= b + 1e-9 for c, b in zip(careful, bound, strict=True))
    assert max(c / b for c, b in zip(careful, bound, strict=True)) > 0.95
    assert bound[0] < 0.26 * rate


@pytest.mark.parametrize("field, value", [
    ("caution_time", -1.0), ("caution_floor", 0.0), ("caution_floor", 1.5),
    ("caution_start", 0.0), ("caution_start", 1.5),
])
def test_bad_caution_settings_name_the_field(field: str, value: float) -> None:
    with pytest.raises(ConfigError, match=f"controller.{field}"):
        ControllerConfig(**{field: value})


def _body_steps(config: ControllerConfig, ticks: int) -> tuple[list[float], list[int]]:
    """Per-tick body progress [m] (how far the supporting feet moved back) and refusals so
    far, on ground that never answers a swinging foot."""
    ctl = FreeGaitController(ROBOT, config)
    feet = ROBOT.references_in_body.copy()
    ctl.reset(Sensors(0.0, feet, np.ones(6, bool), 0.0, 0.0))
    go = DrivingCommand()
    t, steps, refusals = 0.0, [], []
    for _ in range(ticks):
        t += 0.01
        stance = np.array([p == "support" for p in ctl.stats.phases])
        new = ctl.step(Observation(Sensors(t, feet, stance, 0.0, 0.0), go)).feet_in_body
        both = stance & np.array([p == "support" for p in ctl.stats.phases])
        moved = np.hypot(*(new[both, :2] - feet[both, :2]).T)
        steps.append(float(np.max(moved)) if both.any() else 0.0)
        refusals.append(ctl.stats.retries)
        feet = new
    return steps, refusals


def test_the_body_slows_after_a_refusal() -> None:
    base = ControllerConfig(speed=0.2)
    rate = base.speed * 0.01  # the straight command's progress limit per tick [m]
    plain, _ = _body_steps(base, 300)
    careful, refusals = _body_steps(ControllerConfig(speed=0.2, caution_time=3.0), 300)
    first = next(i for i, n in enumerate(refusals) if n >= 1)
    assert max(plain[first + 1:]) > 0.6 * rate  # without caution the body goes on at speed
    # One refusal or more: at most half the rate, until the count decays.
    assert max(careful[first + 1:first + 50]) <= 0.5 * rate + 1e-9
    # and it covers less ground meanwhile (over the whole run both end at the workspaces'
    # walls, after searches that differ in timing, so the totals say nothing).
    assert sum(careful[first + 1:first + 50]) < sum(plain[first + 1:first + 50])
