"""When a leg steps under a fixed-phase baseline gait (tripod, ripple, wave).

Plain schedule: the pattern is fixed, so there is no stability check before a lift (that
check is part of the free gait's step rule); only a lift that would leave fewer than three
feet on the ground waits. A leg whose turn comes while it is still swinging lifts as soon as
it lands; its next turn stays on the gait's grid. A turn whose step would be pointless (stop
command) is skipped.

Adaptive schedule (``*_adaptive``): the same pattern on a clock that is held at a lift until
every leg the pattern has on the ground then has touched down and, when a margin function is
given, until the lift leaves the required static margin. Meanwhile the leg keeps its turn as
the free gait's unloading turn, so the body sways over the other feet. This is how
fixed-gait controllers on real robots walk rough ground: the next legs lift on touch-down of
the previous ones, not on the clock.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from freegait.controller.gait import choose_lifts
from freegait.controller.legs import Legs
from freegait.controller.periodic import PeriodicGait

Array = NDArray[np.float64]
MarginOf = Callable[[NDArray[np.bool_]], float]

#: Slack [s] in comparing the clock with a scheduled lift time.
SCHEDULE_SLACK_S = 1e-9
#: Slack [cycles] in comparing the adaptive clock's phase with a lift phase.
PHASE_SLACK = 1e-9


def _no_margin(_: NDArray[np.bool_]) -> float:
    return 0.0


class PeriodicStepRule:
    """Lifts each leg when its phase of the gait's cycle comes.

    Attributes:
        unloading: under the adaptive schedule, the leg whose lift waits for the body to
            sway over the other feet; otherwise ``None``.
        holds: ticks the adaptive clock was held.
    """

    def __init__(self, gait: PeriodicGait, swing_time: float) -> None:
        self._gait = gait
        self._swing_time = swing_time
        self._period = gait.cycle_time(swing_time)
        self._down = gait.down_at_lift()
        self._next_lift: Array | None = None
        self._phase = 0.0
        self._time: float | None = None
        self.unloading: int | None = None
        self.holds = 0

    def reset(self) -> None:
        self._next_lift = None
        self._phase = 0.0
        self._time = None
        self.unloading = None
        self.holds = 0

    def forget(self, leg: int) -> None:
        """Lifts outside the schedule (a lost foothold) leave the schedule as it is."""

    def decide(
        self,
        t: float,
        legs: Legs,
        lags: Array,
        worth: NDArray[np.bool_],
        *,
        margin_of: MarginOf | None = None,
        required_margin: float = 0.0,
    ) -> list[int]:
        """Legs whose turn has come, most-lagging first, keeping three feet down.

        ``margin_of(support)`` (the static margin [m] of a support set) and
        ``required_margin`` [m] are used only by the adaptive schedule.
        """
        if self._gait.adaptive:
            return self._decide_adaptive(t, legs, lags, worth, margin_of, required_margin)
        return self._decide_plain(t, legs, lags, worth)

    # ---- the plain schedule: lift times on a fixed grid ------------------------------------
    def _decide_plain(
        self, t: float, legs: Legs, lags: Array, worth: NDArray[np.bool_]
    ) -> list[int]:
        gait = self._gait
        if self._next_lift is None:
            self._next_lift = gait.first_lifts(t, self._swing_time)
        next_lift = self._next_lift
        due = legs.stance & (t >= next_lift - SCHEDULE_SLACK_S)
        skipped = due & ~worth
        if skipped.any():
            next_lift[skipped] = gait.next_lifts(next_lift[skipped], t, self._period)
            due &= worth
        lifted = choose_lifts(due, lags, legs.stance, _no_margin, -np.inf)
        for leg in lifted:
            next_lift[leg] = gait.next_lifts(
                np.array([next_lift[leg]]), t + SCHEDULE_SLACK_S, self._period
            )[0]
        return lifted

    # ---- the adaptive schedule: a phase clock held at unready lifts -----------------------
    def _decide_adaptive(
        self,
        t: float,
        legs: Legs,
        lags: Array,
        worth: NDArray[np.bool_],
        margin_of: MarginOf | None,
        required_margin: float,
    ) -> list[int]:
        if self._next_lift is None:
            # Lift phases [cycles], cumulative: leg i's next lift is at phase offsets[i] + m.
            self._next_lift = self._gait.offsets.copy()
        dt = 0.0 if self._time is None else max(t - self._time, 0.0)
        self._time = t
        target = self._phase + dt / self._period
        lifted: list[int] = []
        support = legs.stance.copy()
        self.unloading = None
        while True:
            phase = float(np.min(self._next_lift))
            if phase > target + PHASE_SLACK:
                self._phase = target
                return lifted
            group = np.flatnonzero(self._next_lift <= phase + PHASE_SLACK)
            go = [int(i) for i in group if worth[i]]
            blocker, unstable = self._blocker(go, support, margin_of, required_margin)
            if blocker is not None:
                # Hold the clock at this lift; the leg keeps its turn (and, when only the
                # margin is short, the body sways off it as for the free gait).
                self._phase = phase
                self.holds += 1
                self.unloading = blocker if unstable else None
                return lifted
            support[go] = False
            lifted += go
            self._next_lift[group] += 1.0

    def _blocker(
        self,
        group: list[int],
        support: NDArray[np.bool_],
        margin_of: MarginOf | None,
        required_margin: float,
    ) -> tuple[int | None, bool]:
        """A leg of ``group`` that may not lift yet (or ``None``), and whether only the
        stability margin stops it."""
        if not group:
            return None, False
        for i in group:
            if not support[i] or not support[self._down[i]].all():
                return i, False
        trial = support.copy()
        trial[group] = False
        if trial.sum() < 3:
            return group[0], False
        if margin_of is not None and margin_of(trial) < required_margin:
            return group[0], True
        return None, False
