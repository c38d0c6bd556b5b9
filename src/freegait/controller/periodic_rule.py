"""When a leg steps under a fixed-phase baseline gait (tripod, ripple, wave).

The pattern is fixed, so there is no stability check before a lift (that check is part of the
free gait's step rule); only a lift that would leave fewer than three feet on the ground
waits. A leg whose turn comes while it is still swinging lifts as soon as it lands; its next
turn stays on the gait's grid. A turn whose step would be pointless (stop command) is skipped.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from freegait.controller.gait import choose_lifts
from freegait.controller.legs import Legs
from freegait.controller.periodic import PeriodicGait

Array = NDArray[np.float64]

#: Slack [s] in comparing the clock with a scheduled lift time.
SCHEDULE_SLACK_S = 1e-9


class PeriodicStepRule:
    """Lifts each leg when its phase of the gait's cycle comes."""

    #: A periodic rule never keeps an unloading turn.
    unloading: int | None = None

    def __init__(self, gait: PeriodicGait, swing_time: float) -> None:
        self._gait = gait
        self._swing_time = swing_time
        self._period = gait.cycle_time(swing_time)
        self._next_lift: Array | None = None

    def reset(self) -> None:
        self._next_lift = None

    def forget(self, leg: int) -> None:
        """Lifts outside the schedule (a lost foothold) leave the schedule as it is."""

    def decide(self, t: float, legs: Legs, lags: Array, worth: NDArray[np.bool_]) -> list[int]:
        """Legs whose turn has come, most-lagging first, keeping three feet down."""
        gait = self._gait
        if self._next_lift is None:
            self._next_lift = gait.first_lifts(t, self._swing_time)
        next_lift = self._next_lift
        due = legs.stance & (t >= next_lift - SCHEDULE_SLACK_S)
        skipped = due & ~worth
        if skipped.any():
            next_lift[skipped] = gait.next_lifts(next_lift[skipped], t, self._period)
            due &= worth
        lifted = choose_lifts(due, lags, legs.stance, lambda _: 0.0, -np.inf)
        for leg in lifted:
            next_lift[leg] = gait.next_lifts(
                np.array([next_lift[leg]]), t + SCHEDULE_SLACK_S, self._period
            )[0]
        return lifted
