"""A live episode: the scenario's robot stepped one control tick at a time, with any command.

:class:`LiveSession` steps the same :class:`~freegait.episode.EpisodeStepper` as
``freegait run`` and logs the same rows, but the command comes from the operator at each
tick instead of a schedule. Every change of command is kept
with the simulated time it took effect, so the episode can be written as a scenario that
``freegait run`` replays tick for tick (:mod:`freegait.live.recording`).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from freegait.command import CommandSchedule, DrivingCommand
from freegait.episode import EpisodeStepper
from freegait.geometry import invert_transform, matrix_to_rpy, transform_points
from freegait.interface import GroundTruth
from freegait.log import LogRecorder
from freegait.metrics import compute_metrics
from freegait.paths import can_move
from freegait.progress import STALL_PROGRESS_M, STALL_WINDOW_S, commanded_progress, pose_samples
from freegait.run import EpisodeResult, _meta, _record
from freegait.scenario import Scenario
from freegait.stability import convex_hull

Array = NDArray[np.float64]


@dataclass(frozen=True)
class CommandChange:
    """A command and the simulated time [s] of the first tick it was in force."""

    time: float
    command: DrivingCommand


class LiveSession:
    """One live episode of ``scenario`` (its ``commands`` and ``duration`` are not used).

    Attributes:
        scenario: the scenario: robot, terrain, simulator, controller, initial stance.
        robot, terrain, sim, controller: built from it; rebuilt by :meth:`reset`.
        changes: the commands given so far, with the times they took effect.
        falls: ticks at which a fall began (the ``fallen`` flag rose).
    """

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.reset()

    # ---- life cycle ---------------------------------------------------------------------
    def reset(self) -> None:
        """Start over: a fresh episode at the initial stance, the recording emptied."""
        # A new stepper (not a reset of the old one), exactly as `freegait run` starts.
        self.episode = EpisodeStepper(self.scenario)
        self.robot, self.terrain = self.episode.robot, self.episode.terrain
        self.sim, self.controller = self.episode.sim, self.episode.controller
        self.truth0: GroundTruth = self.episode.initial_truth
        self.truth: GroundTruth = self.truth0
        self.stance: NDArray[np.bool_] = self.truth0.contact.copy()
        self.changes: list[CommandChange] = []
        self.falls = 0
        self._was_fallen = False
        self._recorder = LogRecorder()
        self._stroke = 0.0
        window = max(1, round(STALL_WINDOW_S / self.scenario.control_dt))
        #: (x, y, yaw, command index) after each of the last ticks.
        self._poses: deque[tuple[float, float, float, int]] = deque(maxlen=window + 1)
        self._wall_start = time.perf_counter()

    @property
    def ticks(self) -> int:
        """Control ticks stepped since the last reset."""
        return self.episode.ticks

    @property
    def time(self) -> float:
        """Simulated time [s] of the last ground truth."""
        return float(self.truth.time)

    @property
    def command(self) -> DrivingCommand:
        """The command in force (a stop before the first)."""
        return self.changes[-1].command if self.changes else DrivingCommand.stop()

    # ---- stepping -----------------------------------------------------------------------
    def step(self, command: DrivingCommand) -> GroundTruth:
        """Advance one control tick under ``command``; returns the ground truth after it."""
        if not self.changes or command != self.changes[-1].command:
            # Effective from this tick's sensor time (the last truth's); the first always
            # from t = 0, as a schedule's must.
            t = float(self.truth.time) if self.changes else 0.0
            self.changes.append(CommandChange(t, command))
        index = len(self.changes) - 1
        tick = dataclasses.replace(self.episode.step(command), command_index=index)
        stats = self.controller.stats
        self._stroke = float(stats.stroke) if stats.stroke else self._stroke
        _record(self._recorder, tick, stats, self.episode)
        truth = tick.truth
        if truth.fallen and not self._was_fallen:
            self.falls += 1
        self._was_fallen = bool(truth.fallen)
        yaw = matrix_to_rpy(truth.body_to_world[:3, :3])[2]
        self._poses.append((float(truth.body_to_world[0, 3]), float(truth.body_to_world[1, 3]),
                            float(yaw), index))
        self.truth, self.stance = truth, np.asarray(tick.action.stance, dtype=bool)
        return truth

    # ---- what was done ------------------------------------------------------------------
    def schedule(self) -> CommandSchedule:
        """The commands given, as the schedule that replays them."""
        changes = self.changes or [CommandChange(0.0, DrivingCommand.stop())]
        return CommandSchedule.from_pairs([(c.time, c.command) for c in changes])

    def result(self) -> EpisodeResult:
        """The episode so far as ``freegait run`` reports one: log and metrics."""
        wall = time.perf_counter() - self._wall_start
        meta = _meta(self.scenario, self.robot, self.terrain, self.controller, self.truth0,
                     self._stroke, wall)
        meta["commands"] = [
            {"t": c.time, "radius": c.command.radius, "crab": c.command.crab,
             "max_speed": c.command.max_speed, "max_yaw_rate": c.command.max_yaw_rate}
            for c in self.changes
        ]
        log = self._recorder.build(meta)
        metrics = compute_metrics(log, self.schedule(), self.terrain)
        return EpisodeResult(log=log, metrics=metrics, scenario=self.scenario,
                             terrain=self.terrain)

    def stalled(self) -> bool:
        """Stalled as the metrics judge it, over the last window: every tick under a command
        that lets the body move, yet less than ``STALL_PROGRESS_M`` of progress along the
        commands in force (:mod:`freegait.progress`)."""
        if len(self._poses) < (self._poses.maxlen or 0):
            return False
        length, speed = self.robot.characteristic_length, self.scenario.controller.speed
        poses = np.array(self._poses)
        used = {int(i) for i in poses[1:, 3]}
        if not all(can_move(self.changes[i].command, length, speed) for i in used):
            return False
        samples = pose_samples(poses[:, :2], poses[:, 2], poses[:, 3].astype(np.int64), None)
        twists = np.array([c.command.twist(length) for c in self.changes])
        return float(np.sum(commanded_progress(samples, twists, length))) < STALL_PROGRESS_M

    # ---- what a display shows -----------------------------------------------------------
    def speed(self, window: float = 1.0) -> float:
        """Planar body speed [m/s] over the last ``window`` [s] (less at the start)."""
        if len(self._poses) < 2:
            return 0.0
        back = min(len(self._poses) - 1, max(1, round(window / self.scenario.control_dt)))
        (x0, y0, _, _), (x1, y1, _, _) = self._poses[-1 - back], self._poses[-1]
        return math.hypot(x1 - x0, y1 - y0) / (back * self.scenario.control_dt)

    def legs_in_world(self) -> Array:
        """(n, 4, 3) leg joint points [m] in the world: hip, knee, ankle, foot."""
        pose = self.truth.body_to_world
        feet_in_body = transform_points(invert_transform(pose), self.truth.feet_in_world)
        q, _ = self.robot.ik(feet_in_body)
        points = self.robot.leg_arrays.joint_points(q)
        return transform_points(pose, points.reshape(-1, 3)).reshape(points.shape)

    def support_polygon(self) -> Array:
        """(m, 3) the support polygon's corners [m]: feet in contact and in stance."""
        feet = self.truth.feet_in_world[self.truth.contact & self.stance]
        if len(feet) < 3:
            return feet
        hull = convex_hull(feet[:, :2])
        z = [feet[np.argmin(np.hypot(*(feet[:, :2] - p).T)), 2] for p in hull]
        return np.column_stack([hull, z])
