"""A tilted body levels about its feet when levelling about its origin is refused.

The attitude step turns the feet about the body's origin, far above them, so a small roll
swings a foot that stands at its workspace's wall outward, and every body step of that
tick is refused. A body tilted from level then stood still for good (a lasting stall of
the PhantomX among holes); it now takes the same attitude step about its feet.
"""

from __future__ import annotations

import numpy as np

from freegait.command import DrivingCommand
from freegait.controller import ControllerConfig
from freegait.controller.body import PIVOT_TILT_RAD, BodyMotion, compose, pivot_shift
from freegait.controller.legs import Legs
from freegait.controller.odometry import Odometry
from freegait.controller.plan import CommandPlan
from freegait.geometry import rot_x, rot_y
from freegait.robot import builtin_robot

ROBOT = builtin_robot("hexapod")
CFG = ControllerConfig()
WS = ROBOT.workspaces
DT = 0.01
LEFT, RIGHT = [0, 1, 2], [3, 4, 5]  # L1 L2 L3, R3 R2 R1


def test_pivot_shift_keeps_the_pivot_fixed_and_moves_the_rest_rigidly() -> None:
    rng = np.random.default_rng(5)
    for _ in range(20):
        rot = rot_y(rng.uniform(-0.3, 0.3)) @ rot_x(rng.uniform(-0.3, 0.3))
        pivot = rng.uniform(-0.2, 0.2, 3)
        shift = pivot_shift(rot, pivot)
        np.testing.assert_allclose(rot @ pivot + shift, pivot, atol=1e-15)
        points = rng.uniform(-0.3, 0.3, (5, 3))
        moved = points @ rot.T + shift
        # Distances to the pivot are kept: a rotation about it.
        np.testing.assert_allclose(np.linalg.norm(moved - pivot, axis=1),
                                   np.linalg.norm(points - pivot, axis=1), atol=1e-14)
        t = compose(0.0, rot, np.eye(3), np.zeros(3), 1.0, shift)
        np.testing.assert_allclose(t[:3, :3] @ pivot + t[:3, 3], pivot, atol=1e-15)


def _rolled_stance() -> Legs:
    """Standing, the left feet 2 cm low in the body frame (the body rolled to the right
    of them), and L2 at its workspace's outer wall, 0.1 mm inside."""
    legs = Legs(ROBOT.references_in_body.copy())
    legs.feet[LEFT, 2] -= 0.02
    outward = np.array([0.0, 1.0])
    legs.feet[1, :2] = WS.centre[1, :2] + (WS.radius[1] - 1e-4) * outward
    return legs


def _excess(legs_feet: np.ndarray) -> np.ndarray:
    return np.asarray(WS.excess(legs_feet))


def test_a_roll_that_would_push_a_foot_through_its_wall_turns_about_the_feet() -> None:
    body = BodyMotion(CFG, ROBOT.references_in_body, WS, ROBOT.characteristic_length)
    plan = CommandPlan.build(DrivingCommand.stop(), ROBOT.references_in_body, WS,
                             ROBOT.characteristic_length, CFG.speed, CFG.stroke_fraction)
    legs = _rolled_stance()
    # The IMU senses the body rolled to the right by 0.1 rad, as the feet say.
    gravity, com = np.array([0.0, -np.sin(0.1), -np.cos(0.1)]), np.zeros(3)
    gain = min(1.0, DT / CFG.balance_time_constant)
    dz, rot = body._posture(DT, gain, legs.feet, legs.bearing)
    roll = float(np.arctan2(rot[2, 1], rot[2, 2]))
    assert roll > 0.0  # the feet turn so the left ones rise toward their references
    about_origin = compose(dz, rot, np.eye(3), np.zeros(3), 1.0)
    tick = body._tick(legs, legs.feet, gravity, com)
    assert not body._feasible(about_origin, tick)  # L2 would leave through its wall

    before = _excess(legs.feet)
    step = body.step(DT, legs, plan, Odometry(), gravity=gravity, com=com,
                     escaping=False, unloading=None)
    np.testing.assert_allclose(step.transform[:3, :3], rot, atol=1e-15)  # the same roll
    moved = legs.feet @ step.transform[:3, :3].T + step.transform[:3, 3]
    after = _excess(moved)
    assert np.all((after <= 0.0) | (after <= before + 1e-12))  # no foot pushed out
    # It turned about the feet's centroid, which stays where it was.
    centre = legs.feet.mean(axis=0)
    np.testing.assert_allclose(moved.mean(axis=0)[:2], centre[:2], atol=1e-12)
    # Repeated, the left feet keep rising toward the references: the body levels (about
    # L2 once the centroid no longer keeps it inside), where before it stood still.
    for _ in range(100):
        step = body.step(DT, legs, plan, Odometry(), gravity=gravity, com=com,
                         escaping=False, unloading=None)
        legs.feet[:] = legs.feet @ step.transform[:3, :3].T + step.transform[:3, 3]
    misfit = legs.feet[:, 2] - ROBOT.references_in_body[:, 2]
    assert np.ptp(misfit) < 0.5 * 0.02


def test_a_body_near_level_or_a_step_that_tilts_it_further_stays_still() -> None:
    # The freeze is kept where it protects: among holes the bearing feet's plane can be
    # wrong, and a body about level, or a step away from level, waits for the legs.
    body = BodyMotion(CFG, ROBOT.references_in_body, WS, ROBOT.characteristic_length)
    plan = CommandPlan.build(DrivingCommand.stop(), ROBOT.references_in_body, WS,
                             ROBOT.characteristic_length, CFG.speed, CFG.stroke_fraction)
    com = np.zeros(3)
    tilt = 0.5 * PIVOT_TILT_RAD
    for gravity in (np.array([0.0, -np.sin(tilt), -np.cos(tilt)]),  # about level
                    np.array([0.0, np.sin(0.1), -np.cos(0.1)])):  # rolled the other way
        legs = _rolled_stance()
        step = body.step(DT, legs, plan, Odometry(), gravity=gravity, com=com,
                         escaping=False, unloading=None)
        np.testing.assert_array_equal(step.transform, np.eye(4))
