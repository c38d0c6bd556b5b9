"""Footholds seen, not only felt: an optional classifier of candidate footholds.

The controller is blind by default: it knows the ground only through its feet. A robot with
perception (a height map, a depth camera) can lend it a classifier that says which
body-frame points are acceptable footholds. The search then tries the accepted candidates
first, in its own order, and the others after them: perception can be wrong, and the feet
keep the last word (a refused foothold is refused whatever was seen). A body-frame target
moves over the ground with the body, so while a foot is carried to its target the target
is judged again every tick and, once rejected, gives way to the next accepted candidate.

:class:`freegait.sim.seen_footholds.GroundTruthFootholds` is the perfect classifier a
simulator can offer, for measuring what perception would buy (docs/mujoco.md, "Footholds
seen").
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: ``points_in_body`` (k, 3) [m] -> (k,) which are acceptable footholds.
FootholdClassifier = Callable[[Array], NDArray[np.bool_]]


def accepted_first(points: Array, classifier: FootholdClassifier | None) -> Array:
    """``points`` (k, 3) reordered: those ``classifier`` accepts first, then the others,
    each group in its original order (unchanged without a classifier or points)."""
    if classifier is None or not len(points):
        return points
    accepted = np.asarray(classifier(points), dtype=bool)
    if accepted.all() or not accepted.any():
        return points
    return np.concatenate([points[accepted], points[~accepted]])
