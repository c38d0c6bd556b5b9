"""Support polygons and static stability margins.

The support polygon is the convex hull of the supporting feet projected along gravity; the
static stability margin is the signed distance from the projected centre of mass to the
nearest polygon edge (positive inside). A hand-written monotone-chain hull is used because
it handles the degenerate cases (two feet, collinear feet) without exceptions and costs a
few microseconds for the <= 8 points of a robot, where a general hull library costs far more
per call in a loop that runs every tick.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def convex_hull(points_xy: ArrayLike) -> Array:
    """Counter-clockwise convex hull (m, 2) of planar points (k, 2); collinear points dropped."""
    pts = np.asarray(points_xy, dtype=float).reshape(-1, 2)
    pts = pts[np.lexsort((pts[:, 1], pts[:, 0]))]
    if len(pts) <= 2:
        return pts

    def half(seq: Array) -> list[Array]:
        out: list[Array] = []
        for p in seq:
            while len(out) >= 2:
                a, b = out[-2], out[-1]
                if (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) <= 1e-15:
                    out.pop()
                else:
                    break
            out.append(p)
        return out

    lower = half(pts)
    upper = half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def polygon_margin(point_xy: ArrayLike, polygon_ccw: ArrayLike) -> float:
    """Signed distance [m] from a point to the boundary of a convex CCW polygon (+ inside).

    With fewer than three vertices the polygon has no interior and the margin is minus the
    distance to the segment or point (never positive).
    """
    p = np.asarray(point_xy, dtype=float)
    poly = np.asarray(polygon_ccw, dtype=float)
    if len(poly) == 0:
        return -np.inf
    if len(poly) == 1:
        return -float(np.hypot(*(p - poly[0])))
    if len(poly) == 2:
        a, b = poly
        ab = b - a
        t = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-300), 0.0, 1.0)
        return -float(np.hypot(*(p - (a + t * ab))))
    a = poly
    b = np.roll(poly, -1, axis=0)
    edge = b - a
    length = np.hypot(edge[:, 0], edge[:, 1])
    cross = edge[:, 0] * (p[1] - a[:, 1]) - edge[:, 1] * (p[0] - a[:, 0])
    signed = cross / length
    inside = float(np.min(signed))
    if inside >= 0:
        return inside
    # Outside: the true distance to the polygon, measured to the nearest edge segment.
    t = np.clip(np.einsum("ij,ij->i", p - a, edge) / length**2, 0.0, 1.0)
    nearest = a + t[:, None] * edge
    return -float(np.min(np.hypot(*(p - nearest).T)))


def static_margin(com: ArrayLike, feet: ArrayLike, gravity: ArrayLike = (0.0, 0.0, -1.0)) -> float:
    """Static stability margin [m] of a centre of mass over supporting feet.

    Args:
        com: (3,) centre of mass, in any frame.
        feet: (k, 3) supporting feet, in the same frame.
        gravity: gravity direction in that frame (need not be unit).
    """
    gx, gy, gz = (float(c) for c in gravity)
    norm = (gx * gx + gy * gy + gz * gz) ** 0.5
    gx, gy, gz = gx / norm, gy / norm, gz / norm
    # Orthonormal basis (e1, e2) of the plane normal to gravity: e1 = g x ex (or g x ey).
    e1 = np.array([0.0, gz, -gy]) if abs(gx) < 0.9 else np.array([-gz, 0.0, gx])
    e1 /= float(np.sqrt(e1 @ e1))
    e2 = np.array([gy * e1[2] - gz * e1[1], gz * e1[0] - gx * e1[2], gx * e1[1] - gy * e1[0]])
    basis = np.stack([e1, e2], axis=1)
    f = np.asarray(feet, dtype=float).reshape(-1, 3)
    if len(f) == 0:
        return -np.inf
    hull = convex_hull(f @ basis)
    return polygon_margin(np.asarray(com, dtype=float) @ basis, hull)
