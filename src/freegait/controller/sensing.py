"""Sensing filtered before it is believed: contact flags with hysteresis.

Physics produces touch-down bounces and contact flicker: a sole sensor reads off for a few
milliseconds while the foot still bears. A contact therefore counts as lost only once the
sensor has been off for ``contact_off_time``; it counts as made at once (a touch-down must
stop the lowering foot without delay).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


class ContactFilter:
    """Contact flags with an off-delay."""

    def __init__(self, n_legs: int, off_time: float) -> None:
        self._off_time = off_time
        self._last_on = np.full(n_legs, -np.inf)
        self.contact = np.zeros(n_legs, dtype=bool)

    def reset(self) -> None:
        self._last_on[:] = -np.inf
        self.contact[:] = False

    def update(self, t: float, raw: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """The filtered flags at time ``t`` [s] from the raw sensor flags."""
        self._last_on[raw] = t
        if self._off_time <= 0.0:
            self.contact = np.array(raw, dtype=bool)
        else:
            self.contact = raw | (t - self._last_on < self._off_time - 1e-12)
        return self.contact
