"""AEP determination (paper section 3): the stroke gamma and the intended footholds."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from freegait.geometry import move_points_planar, progress_behind, twist_components

Array = NDArray[np.float64]


def max_stroke(refs_xy: ArrayLike, radius: ArrayLike, twist: ArrayLike) -> float:
    """Largest progress [m] over which every reference arc stays in its workspace circle.

    Each foot's support arc runs from ``exp(+u/2 twist) r`` (AEP) to ``exp(-u/2 twist) r``
    (PEP); its ends are the farthest points from the reference, at chord distance
    ``2 (s/|w|) sin(|w| u / 4)`` for a foot of speed ``s`` per unit progress. Solving for the
    chord equal to the workspace radius gives the stroke of each leg; the least one wins.
    """
    r = np.asarray(refs_xy, dtype=float)
    rad = np.asarray(radius, dtype=float)
    vx, vy, omega = twist_components(twist)
    speed = np.hypot(vx - omega * r[:, 1], vy + omega * r[:, 0])
    with np.errstate(divide="ignore", invalid="ignore"):
        if abs(omega) < 1e-9:
            per_leg = 2.0 * rad / speed
        else:
            x = np.minimum(rad * abs(omega) / (2.0 * speed), 1.0)
            per_leg = 4.0 * np.arcsin(x) / abs(omega)
    per_leg = np.where(speed > 1e-12, per_leg, np.inf)
    return float(np.min(per_leg))


def intended_aep(refs: ArrayLike, twist: ArrayLike, stroke: float) -> Array:
    """Eq. 2: each reference moved ahead by half the stroke along the command, (n, 3) [m]."""
    r = np.asarray(refs, dtype=float)
    out = r.copy()
    out[:, :2] = move_points_planar(r[:, :2], twist, 0.5 * stroke)
    return out


def lag(feet_xy: ArrayLike, refs_xy: ArrayLike, twist: ArrayLike) -> Array:
    """The paper's angle delta of each foot behind its reference, in progress units [m]."""
    return progress_behind(feet_xy, refs_xy, twist)
