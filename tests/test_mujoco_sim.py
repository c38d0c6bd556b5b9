"""The MuJoCo simulator: standing still, sensors consistent with the truth, falls,
workspace violations, holes, configuration errors and determinism."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

pytest.importorskip("mujoco")

from freegait.errors import ConfigError, SimulationError
from freegait.geometry import matrix_to_rpy
from freegait.interface import Action
from freegait.robot import builtin_robot
from freegait.sim.mujoco_sim import MujocoSimulator
from freegait.terrain import Heightfield, make_terrain
from freegait.terrain.base import sample_axes

ROBOTS = ("hexapod", "octopod", "quadruped")
SMALL = (-1.0, 1.0, -1.0, 1.0)


def _hold(robot, feet=None, stance=None):
    feet = robot.references_in_body if feet is None else feet
    q, ok = robot.ik(feet)
    stance = np.ones(robot.n_legs, bool) if stance is None else stance
    return Action(feet_in_body=feet, joints=q, reachable=ok, stance=stance)


def _sway(robot, t):
    """Feet targets that sway the body in a small circle and bob it up and down."""
    off = np.array([0.03 * math.sin(2 * math.pi * t), 0.02 * math.cos(2 * math.pi * t),
                    0.015 * math.sin(4 * math.pi * t)])
    return _hold(robot, robot.references_in_body - off)


@pytest.mark.parametrize("name", ROBOTS)
def test_standing_ten_seconds(name):
    robot = builtin_robot(name)
    sim = MujocoSimulator(robot, make_terrain("flat"), region=SMALL)
    sim.reset(robot.references_in_body)
    start = sim.truth()
    assert start.time == 0.0
    assert np.all(start.contact)
    assert start.stability_margin > 0.1
    p0 = start.body_to_world[:3, 3].copy()
    worst_fk = 0.0
    for _ in range(round(10.0 / sim.dt)):
        sim.apply(_hold(robot))
        sim.step()
        truth = sim.truth()
        obs = sim.observe()
        assert not truth.fallen
        assert not truth.workspace_violation
        assert np.all(obs.contact)
        pose = truth.body_to_world
        feet_in_body = (truth.feet_in_world - pose[:3, 3]) @ pose[:3, :3]
        worst_fk = max(worst_fk, float(np.max(np.abs(feet_in_body - obs.feet_in_body))))
    drift = float(np.linalg.norm(truth.body_to_world[:3, 3] - p0))
    assert truth.time == pytest.approx(10.0)
    assert drift < 0.01, drift
    assert worst_fk < 1e-6
    # Standing height: mounts at standing_height over the feet, feet a foot radius up.
    assert p0[2] == pytest.approx(robot.standing_height + sim.params.foot_radius, abs=3e-3)


def test_sensors_match_truth_while_moving():
    robot = builtin_robot("hexapod")
    sim = MujocoSimulator(robot, make_terrain("rough", amplitude=0.02, seed=1), region=SMALL)
    sim.reset(robot.references_in_body)
    for k in range(100):
        sim.apply(_sway(robot, k * sim.dt))
        sim.step()
        obs, truth = sim.observe(), sim.truth()
        roll, pitch, _ = matrix_to_rpy(truth.body_to_world[:3, :3])
        assert obs.roll == pytest.approx(roll, abs=1e-6)
        assert obs.pitch == pytest.approx(pitch, abs=1e-6)
        pose = truth.body_to_world
        feet_in_body = (truth.feet_in_world - pose[:3, 3]) @ pose[:3, :3]
        np.testing.assert_allclose(obs.feet_in_body, feet_in_body, atol=1e-6)
        # A foot whose sole feels the ground bears load (the truth may count more feet:
        # side contacts, and the hold after a bounce).
        assert np.all(obs.contact <= truth.contact)
        assert obs.time == pytest.approx(truth.time)
        assert not truth.fallen


def test_body_follows_commanded_sway():
    robot = builtin_robot("hexapod")
    sim = MujocoSimulator(robot, make_terrain("flat"), region=SMALL)
    sim.reset(robot.references_in_body)
    z0 = sim.truth().body_to_world[2, 3]
    # Body 2 cm forward and 2 cm up, ramped over 0.5 s (a step command makes it hop).
    for k in range(100):
        s = min(1.0, (k + 1) / 50)
        sim.apply(_hold(robot, robot.references_in_body - s * np.array([0.02, 0.0, 0.02])))
        sim.step()
    p = sim.truth().body_to_world[:3, 3]
    assert p[0] == pytest.approx(0.02, abs=3e-3)
    assert p[2] - z0 == pytest.approx(0.02, abs=3e-3)


def test_control_dt_must_be_multiple_of_physics_dt():
    robot = builtin_robot("hexapod")
    with pytest.raises(ConfigError) as e:
        MujocoSimulator(robot, make_terrain("flat"), control_dt=0.005, physics_dt=0.002,
                        region=SMALL)
    assert e.value.field == "sim.control_dt"
    with pytest.raises(ConfigError) as e:
        MujocoSimulator(robot, make_terrain("flat"), control_dt=0.001, physics_dt=0.002,
                        region=SMALL)
    assert e.value.field == "sim.control_dt"
    sim = MujocoSimulator(robot, make_terrain("flat"), control_dt=0.006, physics_dt=0.002,
                          region=SMALL)
    assert sim.n_substeps == 3
    assert sim.dt == 0.006


def test_use_before_reset_raises():
    robot = builtin_robot("quadruped")
    sim = MujocoSimulator(robot, make_terrain("flat"), region=SMALL)
    with pytest.raises(SimulationError):
        sim.observe()
    with pytest.raises(SimulationError):
        sim.step()
    with pytest.raises(ConfigError):
        sim.reset(np.zeros((3, 3)))


def _run(robot, terrain, steps):
    sim = MujocoSimulator(robot, terrain, region=SMALL)
    sim.reset(robot.references_in_body)
    states = []
    for k in range(steps):
        sim.apply(_sway(robot, k * sim.dt))
        sim.step()
        states.append(sim.state())
    return np.array(states)


def test_identical_runs_are_identical():
    robot = builtin_robot("hexapod")
    terrain = make_terrain("rough", amplitude=0.03, seed=4)
    a = _run(robot, terrain, 150)
    b = _run(robot, make_terrain("rough", amplitude=0.03, seed=4), 150)
    np.testing.assert_array_equal(a, b)


def test_reset_on_raised_ground_and_reset_again():
    robot = builtin_robot("hexapod")
    sim = MujocoSimulator(robot, make_terrain("flat", height=0.05), region=SMALL)
    sim.reset(robot.references_in_body)
    z = sim.truth().body_to_world[2, 3]
    assert z == pytest.approx(0.05 + robot.standing_height + sim.params.foot_radius, abs=3e-3)
    first = sim.state()
    for k in range(20):
        sim.apply(_sway(robot, k * sim.dt))
        sim.step()
    sim.reset(robot.references_in_body)
    np.testing.assert_array_equal(sim.state(), first)


def test_collapse_is_a_fall():
    robot = builtin_robot("hexapod")
    sim = MujocoSimulator(robot, make_terrain("flat"), region=SMALL)
    sim.reset(robot.references_in_body)
    q = np.tile([0.0, 1.3, 0.2], (robot.n_legs, 1))  # legs folded up: the body drops
    act = Action(robot.references_in_body, q, np.ones(robot.n_legs, bool),
                 np.zeros(robot.n_legs, bool))
    fallen = False
    for _ in range(100):
        sim.apply(act)
        sim.step()
        fallen = fallen or sim.truth().fallen
    assert fallen
    assert sim.body_touches_ground()


def test_workspace_violation():
    robot = builtin_robot("hexapod")
    sim = MujocoSimulator(robot, make_terrain("flat"), region=SMALL)
    sim.reset(robot.references_in_body)
    act = _hold(robot)
    sim.apply(Action(act.feet_in_body, act.joints, np.array([True] * 5 + [False]), act.stance))
    sim.step()
    assert sim.truth().workspace_violation
    # A stance foot pushed 3 cm beyond its workspace radius (slides, still stance).
    feet = robot.references_in_body.copy()
    radius = robot.workspaces.radius[0]
    feet[0, 0] += radius + 0.03
    sim.reset(robot.references_in_body)
    for _ in range(30):
        sim.apply(_hold(robot, feet))
        sim.step()
    assert sim.truth().workspace_violation
    sim.reset(robot.references_in_body)
    sim.apply(_hold(robot))
    sim.step()
    assert not sim.truth().workspace_violation


@dataclass(frozen=True)
class _OneHole:
    """Flat ground with one square pit (a duck-typed terrain for a precise hole test)."""

    centre: tuple[float, float]
    half: float = 0.03
    hole_depth: float = 0.3

    def solid(self, x, y):
        x, y = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float))
        return ~((np.abs(x - self.centre[0]) < self.half)
                 & (np.abs(y - self.centre[1]) < self.half))

    def surface(self, x, y):
        return np.zeros(np.broadcast_shapes(np.shape(x), np.shape(y)))

    def height(self, x, y):
        return np.where(self.solid(x, y), 0.0, -self.hole_depth)

    def heightfield(self, x_min, x_max, y_min, y_max, resolution):
        xs, ys = sample_axes(x_min, x_max, y_min, y_max, resolution)
        return Heightfield(x_min, y_min, resolution, self.height(xs[None, :], ys[:, None]))


def test_foot_over_a_hole_finds_no_support():
    robot = builtin_robot("hexapod")
    ref = robot.references_in_body
    terrain = _OneHole(centre=(ref[0, 0], ref[0, 1]))
    sim = MujocoSimulator(robot, terrain, region=SMALL)
    sim.reset(ref)
    obs = sim.observe()
    assert not obs.contact[0]
    assert np.all(obs.contact[1:])
    feet = ref.copy()
    feet[0, 2] -= 0.04  # reach 4 cm down into the pit: below the surrounding surface
    for _ in range(50):
        sim.apply(_hold(robot, feet))
        sim.step()
    truth = sim.truth()
    assert not truth.contact[0]
    assert truth.feet_in_world[0, 2] < -0.02
    assert not truth.fallen


def test_tripod_stance_and_swing_contact():
    """Lifting one tripod: those feet lose contact, the robot stands on the other three."""
    robot = builtin_robot("hexapod")
    sim = MujocoSimulator(robot, make_terrain("flat"), region=SMALL)
    sim.reset(robot.references_in_body)
    swing = np.array([True, False, True, False, True, False])
    z0 = sim.truth().body_to_world[2, 3]
    for k in range(100):
        feet = robot.references_in_body.copy()
        feet[swing, 2] += 0.04 * min(1.0, (k + 1) / 20)
        sim.apply(_hold(robot, feet, stance=~swing))
        sim.step()
    obs, truth = sim.observe(), sim.truth()
    np.testing.assert_array_equal(obs.contact, ~swing)
    assert not truth.fallen
    assert not truth.workspace_violation
    assert truth.stability_margin > 0.02
    assert abs(truth.body_to_world[2, 3] - z0) < 0.005  # servos carry the load stiffly
    assert np.all(truth.feet_in_world[swing, 2] > 0.04)
    for k in range(60):  # put them down again
        feet = robot.references_in_body.copy()
        feet[swing, 2] += 0.04 * max(0.0, 1.0 - (k + 1) / 20)
        sim.apply(_hold(robot, feet))
        sim.step()
    assert np.all(sim.observe().contact)


def test_gyro_yaw_rate_is_the_mean_rate_over_the_tick():
    robot = builtin_robot("hexapod")
    sim = MujocoSimulator(robot, make_terrain("flat"), region=SMALL)
    sim.reset(robot.references_in_body)
    yaws = [matrix_to_rpy(sim.truth().body_to_world[:3, :3])[2]]
    rates, samples = [], []
    for k in range(150):
        # Feet targets rotated about the body's vertical: the body yaws back and forth.
        a = 0.15 * math.sin(2 * math.pi * k * sim.dt)
        c, s = math.cos(a), math.sin(a)
        feet = robot.references_in_body @ np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
        sim.apply(_hold(robot, feet))
        sim.step()
        yaws.append(matrix_to_rpy(sim.truth().body_to_world[:3, :3])[2])
        rates.append(sim.observe().yaw_rate)
        samples.append(sim._vertical_rate())  # the gyro's last sample alone
    # The yaw change over each tick against the reading after it: the mean rate is the
    # change (1e-6 rad/s measured); a single sample a tick is off by ~0.1 rad/s (the
    # servos' tick-locked ripple).
    change = np.diff(yaws) / sim.dt
    rates_a, samples_a = np.array(rates), np.array(samples)
    assert np.max(np.abs(rates_a)) > 0.3
    mean_error = np.max(np.abs(change - rates_a))
    assert mean_error < 1e-3 * np.max(np.abs(rates_a))
    assert mean_error < 0.05 * np.max(np.abs(change - samples_a))


@pytest.mark.parametrize("kind", ["rough", "forbidden_cells", "slope", "steps", "flat"])
def test_ground_ceiling_bounds_the_terrain_nearby(kind):
    robot = builtin_robot("hexapod")
    terrain = {
        "rough": make_terrain("rough", seed=3, amplitude=0.03),
        "forbidden_cells": make_terrain("forbidden_cells", seed=3,
                                        base={"kind": "rough", "amplitude": 0.03}),
        "slope": make_terrain("slope", angle=0.9, start_distance=0.2),
        "steps": make_terrain("steps", height=0.04, depth=0.05),
        "flat": make_terrain("flat", height=0.1),
    }[kind]
    sim = MujocoSimulator(robot, terrain, region=SMALL)
    ceiling, reach = sim._ceiling, 0.5 * math.hypot(robot.body_length, robot.body_width)
    xs = np.linspace(SMALL[0], SMALL[1], 601)
    heights = terrain.height(xs[None, :], xs[:, None])
    rng = np.random.default_rng(0)
    for x, y in rng.uniform(-0.9, 0.9, (300, 2)):
        near = np.hypot(xs[None, :] - x, xs[:, None] - y) <= reach
        top = float(np.max(heights[near]))
        assert top <= ceiling.at(x, y), (x, y)
        assert ceiling.at(x, y) - top < 0.25 + 0.1 * (kind == "slope")  # a useful bound
    assert ceiling.at(5.0, 0.0) == math.inf


def test_foot_loads_carry_the_weight_when_standing():
    robot = builtin_robot("hexapod")
    sim = MujocoSimulator(robot, make_terrain("flat"), region=SMALL)
    sim.reset(robot.references_in_body)
    for _ in range(50):
        sim.apply(_hold(robot))
        sim.step()
    weight = float(np.sum(sim.model.body_mass)) * 9.81
    loads = sim.foot_loads()
    assert np.all(loads > sim.contact_threshold)
    assert loads.sum() == pytest.approx(weight, rel=0.02)
    assert np.all(sim.truth().contact)


def test_a_lifted_foot_supports_for_the_hold_time_only():
    from freegait.sim.mujoco_sim import SUPPORT_HOLD

    robot = builtin_robot("hexapod")
    sim = MujocoSimulator(robot, make_terrain("flat"), region=SMALL)
    sim.reset(robot.references_in_body)
    feet = robot.references_in_body.copy()
    feet[0, 2] += 0.04  # lift L1 (the others hold the body)
    lifted_at = None
    for _ in range(30):
        sim.apply(_hold(robot, feet))
        sim.step()
        loaded = sim.foot_loads()[0] > sim.contact_threshold
        if lifted_at is None and not loaded:
            lifted_at = sim.data.time
        if lifted_at is not None:
            since = sim.data.time - lifted_at
            # Unloaded since `since`: it supports while its last load is within the hold.
            assert sim.truth().contact[0] == (since + sim.dt <= SUPPORT_HOLD + 1e-9)
    assert lifted_at is not None
    assert not sim.truth().contact[0] and np.all(sim.truth().contact[1:])

