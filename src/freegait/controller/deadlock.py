"""Deadlock detection and the paper's escape by trajectory-free balance (section 5.2).

Constrained to its arc, the body can be blocked: a supporting leg at its workspace limit that
may not step stops the progress of all. When the progress has been blocked with no leg
swinging for ``deadlock_time``, the body moves by trajectory-free balance (eq. 5) until a
leg touches down or ``escape_time`` has passed.
"""

from __future__ import annotations

from freegait.controller.config import ControllerConfig


class DeadlockMonitor:
    """Watches for a blocked body and times the escapes.

    Attributes:
        escapes: escapes started since reset.
    """

    def __init__(self, config: ControllerConfig) -> None:
        self._config = config
        self._stuck_time = 0.0
        self._escape_until: float | None = None
        self.escapes = 0

    def reset(self) -> None:
        self._stuck_time = 0.0
        self._escape_until = None
        self.escapes = 0

    @property
    def escaping(self) -> bool:
        """An escape is in progress: the body moves by trajectory-free balance."""
        return self._escape_until is not None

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
        """One tick's verdict, after the body moved (``progressing``, ``blocked``)."""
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
            self._escape_until = t + cfg.escape_time
            self.escapes += 1
            self._stuck_time = 0.0
