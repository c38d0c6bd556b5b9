"""Wall-clock pacing: hold simulated time to real time, scaled by a rate.

The pacer keeps an anchor (wall time, simulated time) and sleeps until the wall clock
reaches the anchor plus the simulated time elapsed since, divided by ``rate``. When the
simulation falls behind by more than ``max_lag`` [s] (a slow machine, a pause), it
re-anchors instead of racing to catch up, so the view never jumps ahead in a burst.
The clock and the sleep are injected, so tests run on a fake clock.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from freegait.errors import ConfigError


@dataclass
class Pacer:
    """Paces a loop that advances simulated time.

    Attributes:
        rate: simulated seconds per wall second (1: real time).
        max_lag: wall delay [s] beyond which the pacer re-anchors instead of catching up.
        clock: wall clock [s] (monotonic).
        sleep: sleeps a number of wall seconds.
    """

    rate: float = 1.0
    max_lag: float = 0.25
    clock: Callable[[], float] = time.monotonic
    sleep: Callable[[float], None] = time.sleep
    _anchor: tuple[float, float] | None = field(default=None, init=False)
    lagging: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        for name in ("rate", "max_lag"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ConfigError(name, f"must be a finite number > 0, got {value!r}")

    def anchor(self, sim_time: float) -> None:
        """Start pacing from ``sim_time`` [s] now (after a start, a pause or a reset)."""
        self._anchor = (self.clock(), sim_time)

    def wait(self, sim_time: float) -> float:
        """Sleep until the wall clock catches up with ``sim_time`` [s].

        Returns:
            The wall time [s] slept (0 when behind).
        """
        if self._anchor is None:
            self.anchor(sim_time)
            return 0.0
        wall0, sim0 = self._anchor
        due = wall0 + (sim_time - sim0) / self.rate
        now = self.clock()
        if due > now:
            self.lagging = False
            self.sleep(due - now)
            return due - now
        if now - due > self.max_lag:
            self.lagging = True
            self._anchor = (now, sim_time)
        return 0.0
