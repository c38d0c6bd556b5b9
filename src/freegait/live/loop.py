"""The live loop: operator actions in, paced control ticks, snapshots out.

:class:`LiveLoop` owns a :class:`~freegait.live.session.LiveSession`, the operator's
:class:`~freegait.live.commands.CommandSource` and a :class:`~freegait.live.pacing.Pacer`.
Actions arrive from any thread (a key callback, a websocket) through :meth:`LiveLoop.press`
and are applied between ticks; :meth:`LiveLoop.snapshot` gives a display what to draw.
"""

from __future__ import annotations

import math
import queue
import threading
import time
from typing import Any

import numpy as np

from freegait.errors import ConfigError
from freegait.geometry import matrix_to_rpy
from freegait.live.commands import ACTIONS, CommandSource, describe_command, twist_limits
from freegait.live.pacing import Pacer
from freegait.live.session import LiveSession

#: Wall time [s] the loop idles between checks while paused.
IDLE_S = 0.02


def _rounded(array: Any, digits: int = 4) -> Any:
    return np.round(np.asarray(array, dtype=float), digits).tolist()


class LiveLoop:
    """Steps a live session at wall-clock pace under the operator's actions.

    Attributes:
        session: the live episode.
        source: the operator's command.
        pacer: holds simulated time to the wall clock.
        paused: no ticks except single steps.
        lock: held while a tick runs or a snapshot is taken.
    """

    def __init__(self, session: LiveSession, pacer: Pacer | None = None) -> None:
        self.session = session
        self.source = CommandSource(twist_limits(session.robot, session.scenario.controller))
        self.pacer = pacer if pacer is not None else Pacer()
        self.paused = False
        self.lock = threading.Lock()
        self._actions: queue.SimpleQueue[str] = queue.SimpleQueue()
        self._single_steps = 0
        self.resets = 0

    def press(self, action: str) -> None:
        """Queue an action (one of :data:`~freegait.live.commands.ACTIONS`); thread-safe."""
        if action not in ACTIONS:
            raise ConfigError("action", f"unknown {action!r}; allowed: {', '.join(ACTIONS)}")
        self._actions.put(action)

    def _apply(self, action: str) -> None:
        if action == "reset":
            self.session.reset()
            self.source.apply("stop")
            self.resets += 1
            self.pacer.anchor(self.session.time)
        elif action == "pause":
            self.paused = not self.paused
            self.pacer.anchor(self.session.time)
        elif action == "step":
            self.paused = True
            self._single_steps += 1
        else:
            self.source.apply(action)

    def advance(self) -> bool:
        """Apply the queued actions, then step one tick unless paused; True if it stepped."""
        with self.lock:
            while not self._actions.empty():
                self._apply(self._actions.get())
            if self.paused:
                if self._single_steps == 0:
                    return False
                self._single_steps -= 1
            self.session.step(self.source.command())
            return True

    def run(self, stop: threading.Event, max_ticks: int | None = None) -> None:
        """Advance at wall-clock pace until ``stop`` is set (or ``max_ticks`` were stepped)."""
        self.pacer.anchor(self.session.time)
        ticks = 0
        while not stop.is_set() and (max_ticks is None or ticks < max_ticks):
            if self.advance():
                ticks += 1
                if not self.paused:
                    self.pacer.wait(self.session.time)
                    continue
            time.sleep(IDLE_S)
            self.pacer.anchor(self.session.time)

    def snapshot(self) -> dict[str, Any]:
        """What a display shows, JSON-ready: pose, legs, support, command, readouts."""
        with self.lock:
            s = self.session
            truth = s.truth
            pose = truth.body_to_world
            roll, pitch, yaw = matrix_to_rpy(pose[:3, :3])
            vx, vy, wz = self.source.twist()
            start = s.truth0.body_to_world[:3, 3]
            return {
                "t": round(s.time, 4),
                "ticks": s.ticks,
                "body_xyz": _rounded(pose[:3, 3], 5),
                "body_rotation": _rounded(pose[:3, :3], 5),
                "body_rpy": _rounded([roll, pitch, yaw]),
                "distance_m": round(float(np.hypot(*(pose[:2, 3] - start[:2]))), 5),
                "speed_mps": round(s.speed(), 4),
                "legs": _rounded(s.legs_in_world()),
                "contact": [bool(c) for c in truth.contact],
                "stance": [bool(c) for c in s.stance],
                "support": _rounded(s.support_polygon()),
                "margin_m": round(truth.stability_margin, 4)
                if math.isfinite(truth.stability_margin) else None,
                "fallen": bool(truth.fallen),
                "falls": s.falls,
                "stalled": s.stalled(),
                "command": describe_command(s.command),
                "twist": [round(vx, 4), round(vy, 4), round(wz, 4)],
                "level": self.source.level,
                "paused": self.paused,
                "lagging": self.pacer.lagging,
                "resets": self.resets,
            }

    def scene(self) -> dict[str, Any]:
        """The static part of the view: robot dimensions, leg names, terrain heights."""
        s = self.session
        robot = s.robot
        x0, x1, y0, y1 = s.scenario.mujoco.region  # the kinematic view shows as much
        resolution = 0.04
        field = s.terrain.heightfield(x0, x1, y0, y1, resolution)
        heights = np.where(np.isfinite(field.heights), field.heights, -0.2)
        return {
            "robot": robot.name,
            "leg_names": list(robot.leg_names),
            "body_size": [robot.body_length, robot.body_width, robot.body_height],
            "sim": s.scenario.sim,
            "terrain": {
                "kind": s.scenario.terrain_kind,
                "x_min": field.x_min, "y_min": field.y_min, "resolution": field.resolution,
                "nx": int(heights.shape[1]), "ny": int(heights.shape[0]),
                "heights": _rounded(heights.ravel(), 4),
            },
        }
