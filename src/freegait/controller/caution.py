"""Caution: the body slows down where the ground keeps refusing footholds.

Each refusal (a foot that found no ground where it was sent) is evidence that footholds are
scarce here. While the feet search, the supporting legs carry the body on and reach the
rear of their workspaces, where they can no longer lift; at speed, a refused foot of a
tripod leaves three feet under a moving body. So the body's progress rate is scaled by
``1 / (1 + r)``, never below ``caution_floor`` of it, where ``r`` counts the refusals with
an exponential decay of time constant ``caution_time``: one refusal halves the rate, which
recovers over a few seconds of ground that bears. Ground not yet felt can start the walk
cautious (``start``): the count starts where that share of the rate puts it, and the body
earns its speed on ground that bears. Only the feet tell the controller about the ground;
nothing here looks ahead (docs/controller.md, "Caution").
"""

from __future__ import annotations

import math


class Caution:
    """The share of the commanded progress rate the body may use, from recent refusals.

    Args:
        time_constant: decay time constant [s] of the refusal count; 0 turns caution off
            (the share is always 1).
        floor: least share of the rate, in (0, 1].
        start: the share at the start, in (0, 1] (1: the walk starts at the full rate):
            the count starts at ``1 / start - 1`` refusals.
    """

    def __init__(self, time_constant: float, floor: float, start: float = 1.0) -> None:
        self._tau = time_constant
        self._floor = floor
        self._start_count = 1.0 / start - 1.0
        self._count = self._start_count
        self._seen = 0

    @property
    def enabled(self) -> bool:
        return self._tau > 0.0

    @property
    def count(self) -> float:
        """The decayed refusal count ``r``."""
        return self._count

    def reset(self) -> None:
        self._count = self._start_count
        self._seen = 0

    def update(self, dt: float, refusals: int) -> float:
        """Advance by ``dt`` [s] given the total refusals so far; return the rate share."""
        if not self.enabled:
            return 1.0
        fresh = refusals - self._seen
        self._seen = refusals
        self._count = self._count * math.exp(-dt / self._tau) + max(fresh, 0)
        return max(self._floor, 1.0 / (1.0 + self._count))
