"""A retry after a refusal probes only ``probe_depth`` below the ground the foot left.

The foot of a refused swing is among holes: going down to the workspace's bottom again
costs twice the depth at every probe. The first attempt of a swing still goes down to the
bottom (a step down is found), and ``probe_depth = 0`` keeps every attempt at the bottom.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from freegait.controller import ControllerConfig
from freegait.controller.footholds import FootholdSearch
from freegait.controller.odometry import Odometry
from freegait.controller.swing import Swing, SwingLimits, SwingPhase, advance
from freegait.errors import ConfigError
from freegait.robot import builtin_robot

ROBOT = builtin_robot("hexapod")
WS = ROBOT.workspaces
REFS = ROBOT.references_in_body
BOTTOM = WS.centre[:, 2] - WS.z_below
LIMITS = SwingLimits(
    swing_time=0.4, vertical_speed=0.35, horizontal_speed=0.3,
    bottom_z=BOTTOM, top_z=WS.centre[:, 2] + WS.z_above, reference_z=REFS[:, 2],
    probe_depth=ControllerConfig().probe_depth,
)
DT = 0.01
PROBE = 0.03  # [m]; the default is 0 (off)


def _lowest_point(swing: Swing, limits: SwingLimits, leg: int = 0) -> tuple[float, int]:
    """Advance a swing over ground that never answers until the ground refuses it: the
    lowest foot height [m] reached while lowering and the ticks it took."""
    lowest = np.inf
    for tick in range(1, 1000):
        refused = advance(swing, leg, DT, limits)
        if swing.phase is SwingPhase.LOWER:
            lowest = min(lowest, float(swing.foot[2]))
        if refused:
            return lowest, tick
    raise AssertionError("the swing was never refused")


def _first_and_retry(depth: float, liftoff_dz: float = 0.0) -> tuple[float, float, int]:
    """A swing of L1 from ``liftoff_dz`` [m] above its reference, refused once: the lowest
    points [m] of its first attempt and of its retry, and the ticks the retry took."""
    limits = replace(LIMITS, probe_depth=depth)
    search = FootholdSearch(ControllerConfig(), REFS, WS, LIMITS.top_z, Odometry())
    liftoff = REFS[0] + np.array([0.0, 0.0, liftoff_dz])
    swing = search.start_swing(0, liftoff, REFS[0] + np.array([0.03, 0.0, 0.0]))
    first, _ = _lowest_point(swing, limits)
    search.refuse(0, swing, swing.foot)
    assert swing.retrying and swing.phase is SwingPhase.LIFT
    retry, ticks = _lowest_point(swing, limits)
    return first, retry, ticks


@pytest.mark.parametrize("liftoff_dz", [0.0, 0.015, -0.012])
def test_a_retry_is_refused_probe_depth_below_the_ground_it_left(liftoff_dz: float) -> None:
    first, retry, _ = _first_and_retry(PROBE, liftoff_dz)
    # The first attempt goes down to the workspace's bottom.
    assert first == pytest.approx(BOTTOM[0], abs=1e-12)
    ground = min(float(REFS[0, 2]) + liftoff_dz, float(REFS[0, 2]))
    assert retry == pytest.approx(max(BOTTOM[0], ground - PROBE), abs=1e-12)
    assert retry > first + 0.005


def test_a_shallow_probe_is_quicker_than_one_to_the_bottom() -> None:
    _, deep, deep_ticks = _first_and_retry(0.0)
    _, _, shallow_ticks = _first_and_retry(PROBE)
    assert deep == pytest.approx(BOTTOM[0], abs=1e-12)
    # The probe stops short of the bottom by the difference in depth, at vertical speed.
    floor = float(REFS[0, 2]) - PROBE
    assert floor > BOTTOM[0]
    shorter = (floor - BOTTOM[0]) / (LIMITS.vertical_speed * DT)
    assert deep_ticks - shallow_ticks == pytest.approx(shorter, abs=2)


def test_the_probe_never_goes_below_the_workspace() -> None:
    assert _first_and_retry(0.5)[1] == pytest.approx(BOTTOM[0], abs=1e-12)


def test_probing_is_off_by_default() -> None:
    default = ControllerConfig().probe_depth
    assert _first_and_retry(default)[1] == pytest.approx(BOTTOM[0], abs=1e-12)
    assert _first_and_retry(PROBE)[1] > BOTTOM[0] + 0.005


def test_the_controller_probes_with_its_config() -> None:
    from freegait.controller import FreeGaitController

    ctl = FreeGaitController(ROBOT, ControllerConfig(probe_depth=PROBE))
    assert ctl._limits.probe_depth == PROBE
    np.testing.assert_array_equal(ctl._limits.reference_z, REFS[:, 2])


def test_a_negative_probe_depth_is_refused() -> None:
    with pytest.raises(ConfigError, match="probe_depth"):
        ControllerConfig(probe_depth=-0.01)
