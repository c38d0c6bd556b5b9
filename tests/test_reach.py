"""A probe that ends in the air is no refusal: the foot waits at its floor for the ground.

With the body tipped away from a swinging leg (its corner raised, the other corner down in
holes), the floor of the leg's workspace can lie above the ground the other feet stand on.
Refusing there marks solid ground as a hole and lifts the foot away from where it could
catch the body; instead the swing waits at its floor, and lands once the body tips back.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from freegait.command import DrivingCommand
from freegait.controller import ControllerConfig, FreeGaitController
from freegait.controller.controller import AIR_CLEARANCE_M, gravity_in_body
from freegait.controller.swing import SwingPhase, above_ground
from freegait.interface import Observation, Sensors
from freegait.robot import builtin_robot

ROBOT = builtin_robot("hexapod")
REFS = ROBOT.references_in_body
L2, R_SIDE = 1, (3, 4, 5)  # L1 L2 L3 R3 R2 R1


def test_above_ground_measures_along_the_vertical() -> None:
    tilt = 0.3  # [rad]
    up = np.array([0.0, math.sin(tilt), math.cos(tilt)])
    ground = np.array([[0.2, -0.2, -0.1], [-0.2, -0.2, -0.1]])
    base = float(ground[0] @ up)
    for above, expected in ((0.02, True), (0.005, False), (-0.05, False)):
        # A foot on the +y side whose height along ``up`` is ``base + above``.
        y = 0.2
        z = (base + above - y * up[1]) / up[2]
        assert above_ground(np.array([0.0, y, z]), ground, up, 0.01) is expected
    assert not above_ground(np.zeros(3), np.empty((0, 3)), up, 0.01)


def _controller_with_l2_at_its_floor(roll: float) -> tuple[FreeGaitController, np.ndarray]:
    """A controller whose L2 swing stands at the bottom of its workspace, only the right
    legs sensing the ground, and the IMU reading ``roll`` [rad]."""
    ctl = FreeGaitController(ROBOT, ControllerConfig())
    feet = REFS.copy()
    ctl.reset(Sensors(0.0, feet, np.ones(6, bool), 0.0, 0.0))
    ctl.step(Observation(Sensors(0.01, feet, np.ones(6, bool), 0.0, 0.0), DrivingCommand()))
    ctl._lift(L2)
    swing = ctl._legs.swings[L2]
    swing.foot[2] = float(ctl._limits.bottom_z[L2])
    swing.set_phase(SwingPhase.LOWER)
    sensed = np.zeros(6, bool)
    sensed[list(R_SIDE)] = True
    ctl._legs.sensed = ctl._legs.stance & sensed
    ctl._gravity = gravity_in_body(roll, 0.0)
    ctl.drain_events()
    return ctl, swing.foot.copy()


def _height_over_felt(ctl: FreeGaitController, foot: np.ndarray) -> float:
    up = -ctl._gravity / np.linalg.norm(ctl._gravity)
    felt = ctl._legs.feet[ctl._legs.stance & ctl._legs.sensed]
    return float(foot @ up - np.max(felt @ up))


@pytest.mark.parametrize("roll", [0.0, 0.1, -0.2, 0.35])
def test_a_probe_in_the_air_waits_and_one_over_a_hole_is_refused(roll: float) -> None:
    ctl, foot = _controller_with_l2_at_its_floor(roll)
    in_air = _height_over_felt(ctl, foot) > AIR_CLEARANCE_M
    # Rolled by 0.35 rad the left side is up and L2's floor is in the air; level, it is
    # 5 cm below the right feet.
    assert in_air is (roll >= 0.35)
    swing = ctl._legs.swings[L2]
    ctl._at_floor(L2, swing, foot)
    ctl._at_floor(L2, swing, foot)  # the next tick at the floor
    kinds = [e.kind for e in ctl.drain_events()]
    if in_air:
        assert kinds == ["reach"]  # once per attempt
        assert swing.reaching and swing.retries == 0 and not swing.refused_xy
        assert not ctl._footholds.felt_holes and ctl._footholds.retries == 0
        assert swing.phase is SwingPhase.LOWER  # still waiting at the floor
    else:
        assert kinds[0] == "refusal"
        assert swing.retries >= 1 and ctl._footholds.felt_holes
        assert not swing.reaching


def test_a_new_attempt_waits_afresh() -> None:
    ctl, foot = _controller_with_l2_at_its_floor(0.35)
    swing = ctl._legs.swings[L2]
    ctl._at_floor(L2, swing, foot)
    swing.restart(retry=True)
    assert not swing.reaching
    ctl._at_floor(L2, swing, foot)
    assert [e.kind for e in ctl.drain_events()] == ["reach", "reach"]
