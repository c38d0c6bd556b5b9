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
BOTTOM = WS.centre[:, 2] - WS.z_below
LIMITS = SwingLimits(
    swing_time=0.4, vertical_speed=0.35, horizontal_speed=0.3,
    bottom_z=BOTTOM, top_z=WS.centre[:, 2] + WS.z_above,
)
DT = 0.01
PROBE = 0.03  # [m]; the default is 0 (off)


def _search(cfg: ControllerConfig) -> FootholdSearch:
    return FootholdSearch(
        cfg, ROBOT.references_in_body, WS, WS.centre[:, 2] + WS.z_above, Odometry()
    )


def _lowest_point(swing: Swing, leg: int = 0) -> tuple[float, int]:
    """Advance a swing over ground that never answers until the ground refuses it: the
    lowest foot height [m] reached while lowering and the ticks it took."""
    lowest = np.inf
    for tick in range(1, 1000):
        refused = advance(swing, leg, DT, LIMITS)
        if swing.phase is SwingPhase.LOWER:
            lowest = min(lowest, float(swing.foot[2]))
        if refused:
            return lowest, tick
    raise AssertionError("the swing was never refused")


@pytest.mark.parametrize("liftoff_dz", [0.0, 0.015, -0.012])
def test_a_retry_is_refused_probe_depth_below_the_ground_it_left(liftoff_dz: float) -> None:
    cfg = ControllerConfig(probe_depth=PROBE)
    search = _search(cfg)
    refs = ROBOT.references_in_body
    liftoff = refs[0] + np.array([0.0, 0.0, liftoff_dz])
    swing = search.start_swing(0, liftoff, refs[0] + np.array([0.03, 0.0, 0.0]))
    first, _ = _lowest_point(swing)
    # The first attempt goes down to the workspace's bottom.
    assert first == pytest.approx(BOTTOM[0], abs=1e-12)
    search.refuse(0, swing, swing.foot)
    assert swing.retrying and swing.phase is SwingPhase.LIFT
    retry, _ = _lowest_point(swing)
    ground = min(float(liftoff[2]), float(refs[0, 2]))
    assert retry == pytest.approx(max(BOTTOM[0], ground - cfg.probe_depth), abs=1e-12)
    assert retry > first + 0.005


def test_a_shallow_probe_is_quicker_than_one_to_the_bottom() -> None:
    ticks: dict[float, int] = {}
    for depth in (0.0, PROBE):
        cfg = replace(ControllerConfig(), probe_depth=depth)
        search = _search(cfg)
        refs = ROBOT.references_in_body
        swing = search.start_swing(0, refs[0].copy(), refs[0] + np.array([0.03, 0.0, 0.0]))
        _lowest_point(swing)
        search.refuse(0, swing, swing.foot)
        lowest, ticks[depth] = _lowest_point(swing)
        if depth == 0.0:
            assert lowest == pytest.approx(BOTTOM[0], abs=1e-12)
    # The probe stops short of the bottom by the difference in depth, at vertical speed.
    floor = float(ROBOT.references_in_body[0, 2]) - PROBE
    assert floor > BOTTOM[0]
    shorter = (floor - BOTTOM[0]) / (LIMITS.vertical_speed * DT)
    assert ticks[0.0] - ticks[PROBE] == pytest.approx(shorter, abs=2)


def _retry_lowest(cfg: ControllerConfig) -> float:
    """The lowest point [m] of the retry after one refusal, from the reference stance."""
    search = _search(cfg)
    refs = ROBOT.references_in_body
    swing = search.start_swing(0, refs[0].copy(), refs[0] + np.array([0.03, 0.0, 0.0]))
    _lowest_point(swing)
    search.refuse(0, swing, swing.foot)
    return _lowest_point(swing)[0]


def test_the_probe_never_goes_below_the_workspace() -> None:
    lowest = _retry_lowest(ControllerConfig(probe_depth=0.5))
    assert lowest == pytest.approx(BOTTOM[0], abs=1e-12)


def test_probing_is_off_by_default() -> None:
    assert _retry_lowest(ControllerConfig()) == pytest.approx(BOTTOM[0], abs=1e-12)
    assert _retry_lowest(ControllerConfig(probe_depth=PROBE)) > BOTTOM[0] + 0.005


def test_a_negative_probe_depth_is_refused() -> None:
    with pytest.raises(ConfigError, match="probe_depth"):
        ControllerConfig(probe_depth=-0.01)
