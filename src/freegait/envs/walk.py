"""``freegait/Walk-v0``: walk to goal points with a twist command, as a Gymnasium environment.

One step holds the action's twist for ``action_repeat`` control ticks. See docs/drive.md
for the observation, the reward and the options.
"""

from __future__ import annotations

import dataclasses
import math
import tempfile
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from freegait.command import DrivingCommand
from freegait.episode import EpisodeStepper
from freegait.errors import ConfigError
from freegait.geometry import matrix_to_rpy
from freegait.interface import GroundTruth
from freegait.live.commands import twist_limits
from freegait.run import make_simulator
from freegait.scenario import scenario_from_dict

Array = NDArray[np.float64]


class WalkEnv(gym.Env[NDArray[np.float32], NDArray[np.float32]]):
    """The robot walks towards goal points; the agent gives the body twist.

    Args:
        sim: ``"kinematic"`` or ``"mujoco"``.
        robot: a built-in robot name or a robot file.
        terrain: the ``[terrain]`` table of a scenario (default flat).
        controller: fields of the controller's configuration.
        mujoco: the ``[mujoco]`` table of a scenario.
        initial: ``"reference"`` or ``"random"`` (drawn from the reset seed) initial stance.
        goals: goal points ``(x, y)`` [m] in the world, reached in order; ``None``: one goal
            ``goal_distance`` away in a direction drawn from the reset seed.
        goal_distance: distance [m] of the drawn goal.
        goal_tolerance: a goal is reached within this planar distance [m] of the body centre.
        max_time: simulated time [s] after which the episode is truncated.
        control_dt: control period [s].
        action_repeat: control ticks per step.
        fall_penalty: subtracted from the reward of the step on which the robot falls.
        render_mode: ``None`` or ``"rgb_array"``.
        render_size: ``(width, height)`` [pixels] of rendered frames, even numbers.
    """

    # An instance variable of gymnasium.Env, read from the class by gymnasium.make.
    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}  # noqa: RUF012

    def __init__(self, sim: str = "kinematic", robot: str = "hexapod",
                 terrain: Mapping[str, Any] | None = None,
                 controller: Mapping[str, Any] | None = None,
                 mujoco: Mapping[str, Any] | None = None, initial: str = "reference",
                 goals: Sequence[Sequence[float]] | None = None, goal_distance: float = 1.0,
                 goal_tolerance: float = 0.1, max_time: float = 20.0, control_dt: float = 0.01,
                 action_repeat: int = 10, fall_penalty: float = 1.0,
                 render_mode: str | None = None,
                 render_size: tuple[int, int] = (320, 240)) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ConfigError("render_mode", f"must be None or 'rgb_array', got {render_mode!r}")
        if not isinstance(action_repeat, int) or action_repeat < 1:
            raise ConfigError("action_repeat", f"must be an integer >= 1, got {action_repeat!r}")
        for name, value in (("goal_distance", goal_distance), ("goal_tolerance", goal_tolerance),
                            ("max_time", max_time)):
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ConfigError(name, f"must be a finite number > 0, got {value!r}")
        self.scenario = scenario_from_dict({
            "sim": sim, "control_dt": control_dt, "duration": max_time,
            "robot": {"model": robot}, "terrain": dict(terrain or {}),
            "controller": dict(controller or {}), "mujoco": dict(mujoco or {}),
            "initial": {"feet": initial}, "commands": [{"t": 0.0, "stop": True}],
        })
        self.goals = None if goals is None else _goal_list(goals)
        self.goal_distance, self.goal_tolerance = float(goal_distance), float(goal_tolerance)
        self.max_time, self.action_repeat = float(max_time), action_repeat
        self.fall_penalty = float(fall_penalty)
        self.render_mode, self.render_size = render_mode, tuple(render_size)
        self.robot = self.scenario.build_robot()
        self.terrain = self.scenario.build_terrain()
        self.sim = make_simulator(self.scenario, self.robot, self.terrain)
        limits = twist_limits(self.robot, self.scenario.controller)
        self.limits = limits
        high = np.array([limits.speed, limits.speed, limits.yaw_rate], dtype=np.float32)
        self._box = spaces.Box(-high, high, dtype=np.float32)
        self.action_space = self._box
        n = self.robot.n_legs
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(4 * n + 5,),
                                            dtype=np.float32)
        self._camera: Any = None
        self._command = DrivingCommand.stop()

    # ---- Gymnasium API ------------------------------------------------------------------
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[NDArray[np.float32], dict[str, Any]]:
        """Put the robot at its initial stance at the origin and pick the goal(s).

        ``options["goals"]`` overrides the goals for this episode.
        """
        super().reset(seed=seed)
        scenario = self.scenario
        if scenario.initial == "random":
            draw = int(self.np_random.integers(2**31))
            scenario = dataclasses.replace(scenario, initial_seed=draw)
        goals = (options or {}).get("goals", self.goals)
        if goals is None:
            angle = float(self.np_random.uniform(-math.pi, math.pi))
            goals = [(self.goal_distance * math.cos(angle), self.goal_distance * math.sin(angle))]
        self._goals = _goal_list(goals)
        self._goal_index = 0
        # A fresh stepper (and controller) on the simulator built once: MuJoCo's model is
        # compiled only in __init__.
        self.episode = EpisodeStepper(scenario, make_simulator=lambda *_: self.sim)
        self._command = DrivingCommand.stop()
        self._truth = self.episode.initial_truth
        self._distance = self._goal_distance()
        return self._observation(), self._info(False)

    def step(self, action: Any) -> tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]:
        vx, vy, wz = np.clip(np.asarray(action, dtype=float).reshape(3),
                             self._box.low, self._box.high)
        self._command = DrivingCommand.from_twist(float(vx), float(vy), float(wz))
        fallen = False
        for _ in range(self.action_repeat):
            self._truth = self.episode.step(self._command).truth
            if self._truth.fallen:
                fallen = True
                break
        distance = self._goal_distance()
        reward = self._distance - distance
        self._distance = distance
        done = False
        if distance < self.goal_tolerance:
            self._goal_index += 1
            done = self._goal_index >= len(self._goals)
            if not done:
                self._distance = self._goal_distance()
        if fallen:
            reward -= self.fall_penalty
        truncated = not (done or fallen) and self._truth.time >= self.max_time - 1e-9
        return self._observation(), float(reward), done or fallen, truncated, self._info(fallen)

    def render(self) -> NDArray[np.uint8] | None:
        """An RGB frame (height, width, 3) of the robot, tracked by the camera."""
        if self.render_mode != "rgb_array":
            return None
        from freegait.video import VideoRecorder

        if self._camera is None:
            target = self.sim
            if not hasattr(target, "model"):  # the kinematic simulator: pose a model
                from freegait.live.scene import PosedModel

                target = PosedModel(self.robot, self.terrain, self.scenario.mujoco.region)
            width, height = self.render_size
            self._camera = (target, VideoRecorder(target, tempfile.gettempdir(), width=width,
                                                  height=height))
        target, camera = self._camera
        if target is not self.sim:
            target.pose(self._truth)
        moving = not self._command.is_stop and self._command.radius != 0.0
        support = self._support() + np.array([0.0, 0.0, getattr(target, "lift", 0.0)])
        frame = camera.render(self._command.crab if moving else None, support)
        return np.asarray(frame, dtype=np.uint8)

    def close(self) -> None:
        if self._camera is not None:
            self._camera[1].abort()
            self._camera = None

    # ---- helpers ------------------------------------------------------------------------
    def _goal_distance(self) -> float:
        if self._goal_index >= len(self._goals):
            return 0.0
        gx, gy = self._goals[self._goal_index]
        x, y = self._truth.body_to_world[:2, 3]
        return math.hypot(gx - x, gy - y)

    def _goal_in_body(self) -> Array:
        """The current goal in the body's heading frame (x forward, y left) [m]."""
        index = min(self._goal_index, len(self._goals) - 1)
        pose = self._truth.body_to_world
        yaw = matrix_to_rpy(pose[:3, :3])[2]
        d = np.asarray(self._goals[index]) - pose[:2, 3]
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])

    def _observation(self) -> NDArray[np.float32]:
        sensors = self.sim.observe()
        return np.concatenate([
            np.asarray(sensors.feet_in_body, dtype=float).ravel(),
            np.asarray(sensors.contact, dtype=float),
            [sensors.roll, sensors.pitch, sensors.yaw_rate],
            self._goal_in_body(),
        ]).astype(np.float32)

    def _info(self, fallen: bool) -> dict[str, Any]:
        truth: GroundTruth = self._truth
        return {
            "time": float(truth.time),
            "body_xyz": truth.body_to_world[:3, 3].copy(),
            "goal_index": self._goal_index,
            "goals_reached": self._goal_index,
            "distance_to_goal": self._distance,
            "fallen": fallen,
        }

    def _support(self) -> Array:
        feet = self._truth.feet_in_world[self._truth.contact]
        return feet if len(feet) >= 3 else np.empty((0, 3))


def _goal_list(goals: Sequence[Sequence[float]]) -> list[tuple[float, float]]:
    out = []
    for i, g in enumerate(goals):
        if len(g) != 2 or not all(isinstance(v, (int, float)) and math.isfinite(v) for v in g):
            raise ConfigError(f"goals[{i}]", f"must be [x, y] finite numbers in m, got {g!r}")
        out.append((float(g[0]), float(g[1])))
    if not out:
        raise ConfigError("goals", "must hold at least one goal")
    return out
