"""A retry climbs out of a hole at ``climb_speed``; the first lift and every descent keep the
swing's vertical speed.

Every probe among holes starts with a climb from the bottom of the workspace to the hop's
height: nothing can be met on the way up, so it may be quicker than the descent, which must
meet the ground softly.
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
from freegait.robot import builtin_robot

ROBOT = builtin_robot("hexapod")
WS = ROBOT.workspaces
REFS = ROBOT.references_in_body
VERTICAL = 0.35  # [m/s]
LIMITS = SwingLimits(
    swing_time=0.4, vertical_speed=VERTICAL, horizontal_speed=0.3,
    bottom_z=WS.centre[:, 2] - WS.z_below, top_z=WS.centre[:, 2] + WS.z_above,
    reference_z=REFS[:, 2],
)
DT = 0.001


def _ticks_in(swing: Swing, phase: SwingPhase, limits: SwingLimits) -> tuple[int, float]:
    """Advance ``swing`` over ground that never answers while it is in ``phase``: the
    ticks that took and the height [m] it moved (up or down)."""
    assert swing.phase is phase
    start, ticks = float(swing.foot[2]), 0
    while swing.phase is phase:
        refused = advance(swing, 0, DT, limits)
        ticks += 1
        if refused:
            break
        assert ticks < 100_000
    return ticks, abs(float(swing.foot[2]) - start)


def _refused_swing(limits: SwingLimits) -> tuple[Swing, int, int]:
    """A swing of L1 refused once: its ticks of first lift and of first lowering to the
    bottom, and the swing as it starts its retry (lifting again)."""
    search = FootholdSearch(ControllerConfig(), REFS, WS, limits.top_z, Odometry())
    swing = search.start_swing(0, REFS[0].copy(), REFS[0] + np.array([0.03, 0.0, 0.0]))
    lift_ticks, _ = _ticks_in(swing, SwingPhase.LIFT, limits)
    while swing.phase is not SwingPhase.LOWER:
        advance(swing, 0, DT, limits)
    lower_ticks, _ = _ticks_in(swing, SwingPhase.LOWER, limits)
    assert float(swing.foot[2]) == pytest.approx(float(limits.bottom_z[0]), abs=1e-12)
    search.refuse(0, swing, swing.foot)
    assert swing.retrying and swing.phase is SwingPhase.LIFT
    return swing, lift_ticks, lower_ticks


@pytest.mark.parametrize("factor", [1.0, 2.0, 3.0])
def test_a_retry_climbs_out_at_the_climb_speed(factor: float) -> None:
    limits = replace(LIMITS, climb_speed=factor * VERTICAL)
    swing, _, _ = _refused_swing(limits)
    ticks, height = _ticks_in(swing, SwingPhase.LIFT, limits)
    # The climb's height at the climb speed, to a tick.
    assert height > 0.05
    assert ticks == pytest.approx(height / (factor * VERTICAL * DT), abs=1.0)


def test_the_first_lift_and_the_descents_keep_the_vertical_speed() -> None:
    slow, fast = LIMITS, replace(LIMITS, climb_speed=2.0 * VERTICAL)
    _, lift_slow, lower_slow = _refused_swing(slow)
    swing, lift_fast, lower_fast = _refused_swing(fast)
    assert (lift_fast, lower_fast) == (lift_slow, lower_slow)
    # The retry's descent, after its quick climb and hop, is at the vertical speed.
    while swing.phase is not SwingPhase.LOWER:
        advance(swing, 0, DT, fast)
    ticks, height = _ticks_in(swing, SwingPhase.LOWER, fast)
    # Refused after one whole tick at the bottom.
    assert height > 0.05
    assert ticks == pytest.approx(height / (VERTICAL * DT) + 1.0, abs=1.0)


def test_no_climb_speed_is_the_vertical_speed() -> None:
    a, _, _ = _refused_swing(LIMITS)
    b, _, _ = _refused_swing(replace(LIMITS, climb_speed=VERTICAL))
    for _ in range(400):
        advance(a, 0, DT, LIMITS)
        advance(b, 0, DT, replace(LIMITS, climb_speed=VERTICAL))
        np.testing.assert_array_equal(a.foot, b.foot)


def test_the_controller_climbs_at_its_factor_of_the_lift_speed() -> None:
    cfg = ControllerConfig(climb_speed_factor=1.5)
    limits = FreeGaitController(ROBOT, cfg)._limits
    assert limits.climb_speed == pytest.approx(1.5 * limits.vertical_speed, rel=1e-12)
    assert limits.vertical_speed == pytest.approx(cfg.step_height / (0.25 * cfg.swing_time))


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_a_climb_speed_factor_must_be_positive(bad: float) -> None:
    with pytest.raises(ConfigError, match=r"controller\.climb_speed_factor"):
        ControllerConfig(climb_speed_factor=bad)
