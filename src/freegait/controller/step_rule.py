"""When a leg steps (paper section 4): the free gait's step rule.

A supporting leg may lift when it lags its reference more than both ring neighbours (within
a tolerance), both neighbours support, its foothold would move by at least ``min_step``, it
has been allowed for ``duty_delay``, and the support left keeps the required static margin.
A leg allowed to step but blocked by stability keeps its turn while the body sways over the
other feet (the unloading sway, which the body motion performs).

A leg back on its lift-off point from an aborted search rests for ``return_rest_time``: it
may not lift, and it does not hold its ring neighbours. Lifting again at once would send it
toward the same holes from the same body pose; while it rests the others step and, when the
body is blocked, the deadlock escape moves the body, so its next search starts elsewhere.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from freegait.controller.aep import lag
from freegait.controller.config import ControllerConfig
from freegait.controller.gait import choose_lifts, neighbour_winners
from freegait.controller.legs import Legs
from freegait.controller.plan import CommandPlan
from freegait.robot.workspace import CylinderWorkspaces

Array = NDArray[np.float64]
MarginOf = Callable[[NDArray[np.bool_]], float]

#: On a stop, a leg steps back to its reference only if it is off by this share of the
#: smallest workspace radius (small offsets are not worth a step when standing).
STOP_STEP_SHARE = 0.3
#: Slack [s] in comparing the time a leg has been allowed with ``duty_delay``.
TIME_SLACK_S = 1e-12


def lags_and_distances(legs: Legs, refs: Array, plan: CommandPlan) -> tuple[Array, Array]:
    """Each foot's lag behind its reference [m] (progress units) and distance to its AEP [m]."""
    if plan.is_stop:
        lags = np.hypot(*(legs.feet[:, :2] - refs[:, :2]).T)
    else:
        lags = lag(legs.feet[:, :2], refs[:, :2], plan.twist)
    distance = np.hypot(*(plan.aep[:, :2] - legs.feet[:, :2]).T)
    return lags, distance


def step_threshold(config: ControllerConfig, plan: CommandPlan, ws: CylinderWorkspaces) -> float:
    """Least foothold move [m] that makes a step worth it."""
    if plan.is_stop:
        return max(config.min_step, STOP_STEP_SHARE * float(np.min(ws.radius)))
    return config.min_step


class FreeStepRule:
    """The paper's step rule, with the duty delay and the unloading turn.

    Attributes:
        unloading: the leg whose turn is kept while the body sways off it, if any.
        stuck: on four legs, the leg whose turn it is but which has no room to lift, while
            another leg steps to make room for it (:meth:`decide_crawl`); else ``None``.
    """

    def __init__(self, config: ControllerConfig, neighbours: NDArray[np.int64]) -> None:
        self._config = config
        self._neighbours = neighbours
        n = len(neighbours)
        self._allowed_since: list[float | None] = [None] * n
        self._rest_until = np.full(n, -np.inf)
        self.unloading: int | None = None
        self.stuck: int | None = None

    def reset(self) -> None:
        self._allowed_since = [None] * len(self._neighbours)
        self._rest_until[:] = -np.inf
        self.unloading = None
        self.stuck = None

    def rest(self, leg: int, t: float) -> None:
        """``leg`` landed back from an aborted search at ``t`` [s]: it rests."""
        self._rest_until[leg] = t + self._config.return_rest_time

    def resting(self, t: float) -> NDArray[np.bool_]:
        """Legs resting after an aborted search at ``t`` [s]."""
        resting: NDArray[np.bool_] = self._rest_until > t
        return resting

    def forget(self, leg: int) -> None:
        """``leg`` lifted (for any reason): its wait starts afresh next time."""
        self._allowed_since[leg] = None

    def decide(
        self,
        t: float,
        legs: Legs,
        lags: Array,
        worth: NDArray[np.bool_],
        stroke: float,
        margin_of: MarginOf,
    ) -> list[int]:
        """Legs to lift now, most-lagging first."""
        cfg = self._config
        tolerance = cfg.lag_tolerance * stroke
        # A resting leg does not hold its neighbours; a searching swing does (the paper's
        # rule; docs/controller.md, "A searching neighbour holds").
        resting = self.resting(t) & legs.stance
        allowed = neighbour_winners(
            lags, legs.stance, self._neighbours, tolerance, resting
        ) & worth & ~resting
        ready = np.zeros_like(allowed)
        for i in range(len(allowed)):
            if allowed[i]:
                since = self._allowed_since[i]
                if since is None:
                    self._allowed_since[i] = since = t
                ready[i] = t - since >= cfg.duty_delay - TIME_SLACK_S
            else:
                self._allowed_since[i] = None
        # A leg being unloaded keeps its turn while the sway, which changes every lag,
        # brings the body over the other feet.
        keep = self.unloading
        if (
            keep is not None and legs.stance[keep] and not legs.swings and worth[keep]
            and not resting[keep]
        ):
            ready[keep] = True
        if not ready.any():
            self.unloading = None
            return []
        lifted = choose_lifts(
            ready, lags, legs.stance, margin_of, cfg.stability_margin, self._neighbours
        )
        blocked = [i for i in np.flatnonzero(ready) if i not in lifted]
        if not blocked or legs.swings or lifted:
            # Any leg swinging, those lifted now included, ends the unloading turn.
            self.unloading = None
        elif keep not in blocked:
            self.unloading = int(max(blocked, key=lambda k: lags[k]))
        return lifted

    def decide_crawl(
        self,
        t: float,
        legs: Legs,
        lags: Array,
        worth: NDArray[np.bool_],
        margin_of: MarginOf,
        liftable: list[bool],
        preferred: int | None = None,
    ) -> list[int]:
        """The step rule on four legs, all supporting (docs/controller.md, "Four legs").

        One leg at a time has the turn: the one holding it while it still has room to lift
        (``liftable``: a sway can give its lift the margin), else the most lagging leg that
        is worth stepping and has room. When none has, the most lagging leg worth stepping
        is ``stuck``, and one of its ring neighbours with room (else any other leg with room)
        takes the turn to step for it. The leg with the turn lifts once the support left
        keeps ``stability_margin``; until then it is ``unloading`` and the body sways.
        """
        resting = self.resting(t) & legs.stance
        free = legs.stance & ~resting
        keep = self.unloading
        turn: int | None = None
        if keep is not None and free[keep] and liftable[keep]:
            turn = keep
        elif preferred is not None and free[preferred] and liftable[preferred]:
            # The crawl's plan (controller/crawl_plan.py) names the leg.
            self.stuck = None
            turn = preferred
        else:
            self.stuck = None
            pool = [int(i) for i in np.flatnonzero(free & worth) if liftable[i]]
            if pool:
                turn = max(pool, key=lambda k: lags[k])
            elif (free & worth).any():
                stuck = int(max(np.flatnonzero(free & worth), key=lambda k: lags[k]))
                helpers = [int(n) for n in self._neighbours[stuck] if free[n] and liftable[n]]
                if not helpers:
                    helpers = [int(i) for i in np.flatnonzero(free)
                               if liftable[i] and i != stuck]
                if helpers:
                    turn = max(helpers, key=lambda k: lags[k])
                    self.stuck = stuck
        if turn is None:
            self.unloading = None
            return []
        candidate = np.zeros(len(lags), dtype=bool)
        candidate[turn] = True
        lifted = choose_lifts(
            candidate, lags, legs.stance, margin_of, self._config.stability_margin
        )
        self.unloading = None if lifted else turn
        return lifted
