"""The Gymnasium environment ``freegait/Walk-v0``."""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="the gym extra (pip install 'freegait[gym]')")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import freegait.envs  # noqa: E402
from freegait.live.commands import twist_limits  # noqa: E402

ROUGH = {"kind": "rough", "amplitude": 0.02, "seed": 2}
HAS_MUJOCO = importlib.util.find_spec("mujoco") is not None
SIMS = ["kinematic", pytest.param("mujoco", marks=pytest.mark.skipif(
    not HAS_MUJOCO, reason="MuJoCo is not installed"))]


def make(**kwargs):
    kwargs.setdefault("terrain", ROUGH)
    return gym.make(freegait.envs.ENV_ID, **kwargs)


@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("sim", SIMS)
def test_check_env_passes(sim):
    env = make(sim=sim, max_time=1.0, render_mode="rgb_array")
    check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("sim", SIMS)
def test_same_seed_same_rollout(sim):
    actions = np.random.default_rng(0).uniform(-1, 1, (12, 3)).astype(np.float32)

    def rollout(seed):
        env = make(sim=sim, initial="random", max_time=2.0)
        obs, _ = env.reset(seed=seed)
        trace = [obs]
        for a in actions:
            obs, reward, *_ = env.step(a * env.action_space.high)
            trace.append(np.r_[obs, reward])
        env.close()
        return trace

    a, b, c = rollout(5), rollout(5), rollout(6)
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not np.array_equal(a[0], c[0])  # another seed: another goal and stance


def test_spaces_follow_the_robot_limits():
    env = make(controller={"speed": 0.25})
    unwrapped = env.unwrapped
    limits = twist_limits(unwrapped.robot, unwrapped.scenario.controller)
    assert env.action_space.high == pytest.approx([0.25, 0.25, limits.yaw_rate])
    assert env.action_space.low == pytest.approx(-env.action_space.high)
    assert env.observation_space.shape == (4 * unwrapped.robot.n_legs + 5,)


def test_observation_is_what_the_controller_senses_plus_the_goal():
    env = make(goals=[(0.6, 0.8)])
    obs, info = env.reset(seed=0)
    sim = env.unwrapped.sim
    sensors = sim.observe()
    n = env.unwrapped.robot.n_legs
    assert obs[: 3 * n] == pytest.approx(sensors.feet_in_body.ravel(), abs=1e-6)
    assert obs[3 * n: 4 * n] == pytest.approx(sensors.contact.astype(float))
    # At reset the body is at the origin facing +x: the goal in the body frame is the goal.
    assert obs[-2:] == pytest.approx([0.6, 0.8], abs=1e-5)
    assert info["distance_to_goal"] == pytest.approx(1.0, abs=1e-5)
    # After a spot turn the goal turns the other way in the body frame.
    for _ in range(10):
        obs, *_ = env.step(np.array([0.0, 0.0, env.action_space.high[2]], dtype=np.float32))
    yaw = math.atan2(*env.unwrapped._truth.body_to_world[[1, 0], 0])
    xy = env.unwrapped._truth.body_to_world[:2, 3]
    d = np.array([0.6, 0.8]) - xy
    expected = [math.cos(yaw) * d[0] + math.sin(yaw) * d[1],
                -math.sin(yaw) * d[0] + math.cos(yaw) * d[1]]
    assert yaw > 0.1 and obs[-2:] == pytest.approx(expected, abs=1e-5)


def test_reward_is_the_progress_towards_the_goal():
    env = make(goals=[(2.0, 0.0)], max_time=3.0)
    _, info = env.reset(seed=0)
    start = info["distance_to_goal"]
    total, truncated, terminated = 0.0, False, False
    while not (terminated or truncated):
        _, reward, terminated, truncated, info = env.step(env.action_space.high * [1, 0, 0])
        total += reward
    assert truncated and not terminated and info["time"] == pytest.approx(3.0)
    xy = info["body_xyz"][:2]
    assert total == pytest.approx(start - math.hypot(2.0 - xy[0], -xy[1]), abs=1e-9)
    assert total > 0.3  # it walked towards the goal


def test_goals_are_reached_in_turn_then_the_episode_ends():
    env = make(goals=[(0.3, 0.0), (0.6, 0.0)], goal_tolerance=0.1, max_time=20.0)
    env.reset(seed=0)
    indices = []
    terminated = truncated = False
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(env.action_space.high * [1, 0, 0])
        indices.append(info["goal_index"])
    assert terminated and not info["fallen"] and info["goals_reached"] == 2
    assert indices[0] == 0 and 1 in indices and indices[-1] == 2


def test_a_fall_terminates_with_the_penalty(monkeypatch):
    env = make(goals=[(1.0, 0.0)], fall_penalty=5.0)
    env.reset(seed=0)
    sim = env.unwrapped.sim
    real = sim.truth
    monkeypatch.setattr(sim, "truth", lambda: dataclasses.replace(real(), fallen=True))
    _, reward, terminated, truncated, info = env.step(np.zeros(3, dtype=np.float32))
    assert terminated and not truncated and info["fallen"]
    assert reward == pytest.approx(-5.0, abs=0.01)


def test_vector_env():
    envs = gym.vector.SyncVectorEnv([lambda: make(max_time=1.0) for _ in range(2)])
    obs, info = envs.reset(seed=[0, 1])
    assert obs.shape == (2, envs.single_observation_space.shape[0])
    assert not np.array_equal(obs[0, -2:], obs[1, -2:])  # two goals drawn
    for _ in range(3):
        obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
    assert reward.shape == terminated.shape == truncated.shape == (2,)
    assert np.all(np.isfinite(obs)) and info["time"] == pytest.approx([0.3, 0.3])
    envs.close()


@pytest.mark.skipif(not HAS_MUJOCO, reason="rendering uses MuJoCo")
def test_render_shows_the_robot():
    env = make(render_mode="rgb_array", render_size=(160, 120))
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    # The robot's blue body sits at the centre of the tracking camera's view.
    centre = frame[40:80, 50:110].reshape(-1, 3).astype(int)
    blue = (centre[:, 2] > centre[:, 0] + 40).sum()
    assert blue > 50
    env.close()


def test_goal_seeking_example_reaches_three_goals_kinematic():
    path = Path(__file__).resolve().parents[1] / "examples" / "goal_seeking.py"
    spec = importlib.util.spec_from_file_location("goal_seeking", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["goal_seeking"] = module
    spec.loader.exec_module(module)
    result = module.drive("kinematic")
    assert result["goals_reached"] == 3 and result["falls"] == 0
    # The goals are 1 m apart and the last is at (0, 1).
    assert all(math.dist(a, b) == pytest.approx(1.0)
               for a, b in zip(((0.0, 0.0), *module.GOALS), module.GOALS, strict=False))
    assert math.dist(result["end_xy"], module.GOALS[-1]) < 0.1
