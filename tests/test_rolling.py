"""Rolling soles: joint axes against finite differences of the kinematics, the rolling
shift against the last link's rotation computed independently, and the configuration."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from freegait.controller import ControllerConfig
from freegait.controller.rolling import SoleRolling
from freegait.errors import ConfigError
from freegait.robot import builtin_robot
from freegait.robot.chain import ChainLeg
from freegait.robot.loader import resolve_robot


@pytest.fixture(scope="module", params=["hexapod", "quadruped", "phantomx"])
def robot(request):
    if request.param != "phantomx":
        return builtin_robot(request.param)
    return resolve_robot(str(request.getfixturevalue("phantomx_urdf")))


def _joints(robot, rng, spread=0.15):
    q, ok = robot.ik(robot.references_in_body)
    assert ok.all()
    return q + rng.normal(0.0, spread, q.shape)


def _last_link_rotations(robot, q):
    """The last link's rotation in the body frame, per leg, without ``joint_axes``."""
    out = []
    for spec, qi in zip(robot.legs, q, strict=True):
        leg = spec.geometry
        if isinstance(leg, ChainLeg):
            out.append(leg.last_link_rotation(qi))
        else:  # yaw about z, then the tibia's elevation q1 - q2 in the leg's plane
            heading = leg.mount_yaw + qi[0]
            out.append(Rotation.from_euler("ZY", [heading, -(qi[1] - qi[2])]).as_matrix())
    return np.array(out)


def test_joint_axes_match_finite_differences_of_the_feet(robot):
    rng = np.random.default_rng(3)
    q = _joints(robot, rng)
    axes = robot.joint_axes(q)
    anchors = robot.leg_arrays.joint_points(q)
    np.testing.assert_allclose(np.linalg.norm(axes, axis=-1), 1.0, atol=1e-12)
    h = 1e-6
    for k in range(3):
        dq = np.zeros_like(q)
        dq[:, k] = h
        numeric = (robot.fk(q + dq) - robot.fk(q - dq)) / (2 * h)
        analytic = np.cross(axes[:, k], anchors[:, 3] - anchors[:, k])
        np.testing.assert_allclose(analytic, numeric, atol=1e-8)


def test_rolling_shift_is_the_sphere_rolling_with_the_last_link(robot):
    rng = np.random.default_rng(5)
    radius = 0.012
    q0 = _joints(robot, rng)
    q1 = q0 + rng.normal(0.0, 1e-4, q0.shape)
    up = np.array([0.05, -0.03, 1.0])
    up /= np.linalg.norm(up)
    rolling = SoleRolling(robot, radius)
    sensing = np.ones(robot.n_legs, dtype=bool)
    rolling.record(q0, sensing, up)
    assert rolling.shift() is None  # nothing to compare with yet
    rolling.record(q1, sensing, up)
    shift = rolling.shift()
    assert shift is not None
    turn = Rotation.from_matrix(
        _last_link_rotations(robot, q1) @ np.swapaxes(_last_link_rotations(robot, q0), 1, 2)
    ).as_rotvec()
    expected = radius * np.cross(turn, up)
    assert np.abs(expected).max() > 1e-7
    np.testing.assert_allclose(shift, expected, atol=1e-3 * np.abs(expected).max())


def test_only_feet_that_sensed_the_ground_through_the_tick_roll(robot):
    rng = np.random.default_rng(8)
    q0 = _joints(robot, rng)
    q1 = q0 + 1e-3
    up = np.array([0.0, 0.0, 1.0])
    rolling = SoleRolling(robot, 0.01)
    first = np.ones(robot.n_legs, dtype=bool)
    first[0] = False  # was swinging: it did not roll
    second = np.ones(robot.n_legs, dtype=bool)
    second[1] = False  # lifted this tick
    rolling.record(q0, first, up)
    rolling.record(q1, second, up)
    shift = rolling.shift()
    assert shift is not None
    assert not shift[:2].any()
    assert (np.linalg.norm(shift[2:], axis=1) > 0.0).all()
    rolling.reset()
    rolling.record(q1, second, up)
    assert rolling.shift() is None


def test_point_feet_do_not_roll():
    robot = builtin_robot("hexapod")
    q, _ = robot.ik(robot.references_in_body)
    rolling = SoleRolling(robot, 0.0)
    sensing = np.ones(robot.n_legs, dtype=bool)
    rolling.record(q, sensing, np.array([0.0, 0.0, 1.0]))
    rolling.record(q + 0.01, sensing, np.array([0.0, 0.0, 1.0]))
    assert rolling.shift() is None


def test_foot_radius_defaults_to_the_simulators_and_is_validated():
    assert ControllerConfig().with_feet(0.01).foot_radius == 0.01
    assert ControllerConfig(foot_radius=0.0).with_feet(0.01).foot_radius == 0.0
    assert ControllerConfig(foot_radius=0.02).with_feet(0.01).foot_radius == 0.02
    with pytest.raises(ConfigError, match=r"controller\.foot_radius"):
        ControllerConfig(foot_radius=-0.01)
