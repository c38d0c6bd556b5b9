"""Supporting feet standing in holes: a ground-truth measure of footing (docs/mujoco.md).

In physics a foot that lands on a hole's rim can slide in and go on carrying load against
the hole's wall, its sensor on; the controller then treats it as a support. The episodes
that fall or stall over forbidden cells are those in which supporting feet spend seconds so
(docs/mujoco.md, "Feet that stand in holes"). This module measures it from the log's true
foot positions and the terrain, which the controller never sees.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from freegait.log import EpisodeLog
from freegait.progress import longest_run

#: A foot centre this far [m] below the surface around a hole, over the hole, is in it (a
#: foot standing on the ground has its centre at or above the surface).
IN_HOLE_DEPTH_M = 0.01
#: Ticks whose feet are queried at once: a terrain query's temporaries grow with the number
#: of points (a rough surface's about 200 bytes each), so an hour-long log goes in blocks.
BLOCK_TICKS = 1024


def feet_in_holes(log: EpisodeLog, terrain: Any) -> NDArray[np.bool_]:
    """(T, n) which feet are in a hole each tick: over a hole and ``IN_HOLE_DEPTH_M`` below
    the surface around it. All False on a terrain without holes."""
    feet = np.asarray(log.feet_in_world, dtype=float)
    inside = np.zeros(feet.shape[:2], dtype=bool)
    if not getattr(terrain, "has_holes", False) or feet.size == 0:
        return inside
    depth = float(terrain.hole_depth)
    for start in range(0, len(feet), BLOCK_TICKS):
        block = feet[start:start + BLOCK_TICKS]
        x, y, z = (block[:, :, i].ravel() for i in range(3))
        over = ~np.asarray(terrain.solid(x, y), dtype=bool)
        surface = np.asarray(terrain.hole_floor(x, y), dtype=float) + depth
        inside[start:start + len(block)] = (over & (z < surface - IN_HOLE_DEPTH_M)).reshape(
            block.shape[:2])
    return inside


def hole_stance_metrics(log: EpisodeLog, terrain: Any, dt: float) -> dict[str, float]:
    """``hole_stance_s``: leg-seconds [s] in which a foot the controller treats as supporting
    stands in a hole; ``longest_hole_stance_s``: the longest unbroken such stretch [s] of one
    foot. ``dt`` is the control period [s]."""
    stance = np.asarray(log.stance, dtype=bool)
    held = stance & feet_in_holes(log, terrain)
    longest = max((longest_run(held[:, k]) for k in range(held.shape[1])), default=0)
    return {
        "hole_stance_s": float(np.count_nonzero(held)) * dt,
        "longest_hole_stance_s": float(longest) * dt,
    }
