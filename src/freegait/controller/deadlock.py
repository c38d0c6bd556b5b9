"""Deadlock detection and recovery: by blocked balance (paper section 5.2) and by progress.

Constrained to its arc, the body can be blocked: a supporting leg at its workspace limit that
may not step stops the progress of all. When the progress has been blocked with no leg
swinging for ``deadlock_time``, the body moves by trajectory-free balance (eq. 5) until a
leg touches down or ``escape_time`` has passed (the paper's escape).

On a physical robot a deadlock can also hide behind legs that keep moving: a swing that
never lands, a foot wedged in a hole. So a deadlock is also judged by progress: a window of
``progress_window`` with no completed step and less than ``progress_threshold`` of body
progress under a command that asks to move (or twice that window with steps but still no
progress). Recovery escalates, one level per deadlock, back to the first once the body
progresses: abort the swings in progress to their lift-off points; re-step lost footholds;
then the paper's escape by trajectory-free balance.
"""

from __future__ import annotations

from enum import Enum

import numpy as np
from numpy.typing import NDArray

from freegait.controller.config import ControllerConfig
from freegait.controller.odometry import Odometry

Array = NDArray[np.float64]

#: Windows of stepping without progress, counted in ``progress_window``s, that are a deadlock.
STEPPING_WINDOWS = 2.0


class Recovery(Enum):
    """What the controller does about a deadlock, in escalation order."""

    ABORT_SWINGS = "abort_swings"
    RESTEP_LOST = "restep_lost"
    ESCAPE = "escape"


class DeadlockMonitor:
    """Watches for a blocked or stalled body and times the escapes.

    Attributes:
        escapes: escapes started since reset.
        deadlocks: deadlocks by progress detected since reset.
    """

    def __init__(self, config: ControllerConfig, length: float) -> None:
        self._config = config
        self._length = length
        self._stuck_time = 0.0
        self._escape_until: float | None = None
        self._window_start: float | None = None
        self._window_pose = np.eye(3)
        self._window_steps = 0
        self._stepping_start: float | None = None
        self._stepping_pose = np.eye(3)
        self._level = 0
        self.escapes = 0
        self.deadlocks = 0

    def reset(self) -> None:
        self._stuck_time = 0.0
        self._escape_until = None
        self._window_start = None
        self._stepping_start = None
        self._level = 0
        self.escapes = 0
        self.deadlocks = 0

    @property
    def escaping(self) -> bool:
        """An escape is in progress: the body moves by trajectory-free balance."""
        return self._escape_until is not None

    def escape(self, t: float) -> None:
        """Start a trajectory-free escape at time ``t`` [s]."""
        self._escape_until = t + self._config.escape_time
        self.escapes += 1
        self._stuck_time = 0.0

    def update(
        self,
        t: float,
        dt: float,
        *,
        moving: bool,
        stepping: bool,
        progressing: bool,
        blocked: bool,
        touched: bool,
    ) -> None:
        """The paper's rule, after the body moved (``progressing``, ``blocked``)."""
        cfg = self._config
        if moving and not stepping and not progressing:
            self._stuck_time += dt
        else:
            self._stuck_time = 0.0
        if self._escape_until is not None and (touched or t >= self._escape_until):
            self._escape_until = None
        if (
            self._escape_until is None
            and blocked
            and self._stuck_time >= cfg.deadlock_time
            and cfg.balance == "trajectory"
        ):
            self.escape(t)

    def judge_progress(
        self, t: float, *, moving: bool, new_command: bool, steps: int, odometry: Odometry
    ) -> Recovery | None:
        """The deadlock-by-progress rule; returns the recovery to perform now, if any."""
        cfg = self._config
        if not moving or new_command or self._window_start is None:
            self._restart(t, steps, odometry, stepping_too=True)
            if not moving or new_command:
                self._level = 0
            return None
        progress = odometry.progress(self._window_pose, self._length)
        if progress >= cfg.progress_threshold:
            self._restart(t, steps, odometry, stepping_too=True)
            self._level = 0
            return None
        if steps != self._window_steps:
            self._restart(t, steps, odometry, stepping_too=False)
        assert self._stepping_start is not None
        stepping_stall = (
            t - self._stepping_start >= STEPPING_WINDOWS * cfg.progress_window
            and odometry.progress(self._stepping_pose, self._length) < cfg.progress_threshold
        )
        if t - self._window_start < cfg.progress_window and not stepping_stall:
            return None
        self.deadlocks += 1
        self._restart(t, steps, odometry, stepping_too=True)
        if stepping_stall:
            self._level = len(Recovery) - 1
        recovery = list(Recovery)[min(self._level, len(Recovery) - 1)]
        self._level += 1
        return recovery

    def _restart(self, t: float, steps: int, odometry: Odometry, *, stepping_too: bool) -> None:
        self._window_start = t
        self._window_pose = odometry.pose.copy()
        self._window_steps = steps
        if stepping_too:
            self._stepping_start = t
            self._stepping_pose = odometry.pose.copy()
