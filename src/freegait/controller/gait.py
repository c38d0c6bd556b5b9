"""Gait pattern generation (paper section 4): which supporting legs may lift now."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]


def neighbour_winners(
    lags: Array,
    stance: NDArray[np.bool_],
    neighbours: NDArray[np.int64],
    tolerance: float = 0.0,
    released: NDArray[np.bool_] | None = None,
) -> NDArray[np.bool_]:
    """Supporting legs whose lag exceeds both ring neighbours', both neighbours supporting.

    With ``tolerance = 0`` this is the paper's rule; ties are broken by leg index (the
    lower index wins) so that a symmetric stance, such as every foot on its reference,
    still lets some legs start. A positive ``tolerance`` [m] also admits legs that lag
    their neighbours by less than it; :func:`choose_lifts` then keeps neighbours from
    lifting together (see docs/controller.md: this is what lets a wave-like gait that
    started from a random stance become a tripod).

    A neighbour in ``released`` (a supporting leg resting on its lift-off point after an
    aborted search) does not hold a leg back, whatever its lag: the legs beside it step on
    while it rests (the stability test still decides whether they may).
    """
    n = len(lags)
    idx = np.arange(n)
    winners = stance.copy()
    for k in range(2):
        j = neighbours[:, k]
        ahead = (lags > lags[j] - tolerance) | ((lags == lags[j]) & (idx < j))
        if released is not None:
            ahead |= released[j]
        winners &= ahead & stance[j]
    return winners


#: Lags [m] closer than this are equal when choosing which legs lift first.
LAG_TIE_M = 1e-3


def choose_lifts(
    candidates: NDArray[np.bool_],
    lags: Array,
    stance: NDArray[np.bool_],
    margin_without: Callable[[NDArray[np.bool_]], float],
    required_margin: float,
    neighbours: NDArray[np.int64] | None = None,
) -> list[int]:
    """Among candidate legs, most-lagging first, those whose lift keeps the robot stable.

    ``margin_without(support)`` returns the static margin [m] of the robot on the given
    support set; each accepted lift is removed from the support before the next is checked.
    With ``neighbours``, a leg whose ring neighbour has just been chosen (or swings) is
    skipped.
    """
    support = stance.copy()
    lifted: list[int] = []
    # Lags within LAG_TIE_M are a tie, taken in ring order: a settle of hundredths of a
    # millimetre must not pick two opposite legs first and leave the robot walking in pairs.
    order = sorted(
        np.flatnonzero(candidates), key=lambda k: (-round(float(lags[k]) / LAG_TIE_M), k)
    )
    for i in order:
        if neighbours is not None and not support[neighbours[i]].all():
            continue
        trial = support.copy()
        trial[i] = False
        if trial.sum() >= 3 and margin_without(trial) >= required_margin:
            support = trial
            lifted.append(int(i))
    return lifted
