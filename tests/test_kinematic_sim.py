"""The kinematic simulator's sensors: the gyro's yaw rate and the cached body-frame feet."""

from __future__ import annotations

import math

import numpy as np
import pytest

from freegait.controller import FreeGaitController
from freegait.geometry import invert_transform, matrix_to_rpy, transform_points, wrap_angle
from freegait.interface import Observation
from freegait.scenario import load_scenario
from freegait.sim.kinematic import KinematicSimulator, _yaw_rate

TURN = """duration = 3.0
[terrain]
kind = "{kind}"
[[commands]]
t = 0.0
radius = 0.0
"""


def _episode(kind: str):
    scenario = load_scenario(TURN.format(kind=kind))
    robot = scenario.build_robot()
    sim = KinematicSimulator(robot, scenario.build_terrain(), control_dt=scenario.control_dt)
    controller = FreeGaitController(robot, scenario.controller)
    sim.reset(scenario.initial_feet(robot))
    controller.reset(sim.observe())
    command = scenario.schedule.commands[0]
    for _ in range(scenario.n_ticks):
        before = sim.truth().body_to_world
        sensors = sim.observe()
        sim.apply(controller.step(Observation(sensors, command)))
        sim.step()
        yield sim, before, sim.truth().body_to_world


def test_yaw_rate_is_the_yaw_change_per_tick_on_level_ground():
    turned = 0.0
    for sim, before, after in _episode("flat"):
        rate = sim.observe().yaw_rate
        dyaw = float(wrap_angle(matrix_to_rpy(after[:3, :3])[2] - matrix_to_rpy(before[:3, :3])[2]))
        assert rate * sim.dt == pytest.approx(dyaw, abs=1e-12)
        turned += dyaw
    assert abs(turned) > 0.2  # the robot did turn on the spot


def test_sensors_are_the_state_in_the_body_frame_on_rough_ground():
    for sim, _, after in _episode("rough"):
        obs = sim.observe()
        truth = sim.truth()
        np.testing.assert_array_equal(
            obs.feet_in_body, transform_points(invert_transform(after), truth.feet_in_world))
        roll, pitch, _ = matrix_to_rpy(after[:3, :3])
        assert (obs.roll, obs.pitch) == (roll, pitch)
        obs.feet_in_body[:] = 0.0  # the reading is a copy: the state is untouched
        assert np.any(sim.observe().feet_in_body != 0.0)


@pytest.mark.parametrize("axis", [(0.0, 0.0, 1.0), (0.3, -0.2, 0.9), (1.0, 0.0, 0.0)])
@pytest.mark.parametrize("angle", [0.0, 1e-7, 0.01, 0.5])
def test_yaw_rate_is_the_vertical_component_of_the_rotation_vector(axis, angle):
    from scipy.spatial.transform import Rotation

    a = np.array(axis) / np.linalg.norm(axis)
    before = Rotation.from_euler("zyx", [0.3, 0.1, -0.2]).as_matrix()
    step = Rotation.from_rotvec(angle * a).as_matrix()
    got = _yaw_rate(before, step @ before, 0.01)
    assert got == pytest.approx(angle * a[2] / 0.01, abs=1e-9)
    assert math.isfinite(got)
