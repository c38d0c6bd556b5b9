"""Support polygons and static stability margins.

The support polygon is the convex hull of the supporting feet projected along gravity; the
static stability margin is the signed distance from the projected centre of mass to the
nearest polygon edge (positive inside). A hand-written monotone-chain hull is used because
it handles the degenerate cases (two feet, collinear feet) without exceptions and costs a
few microseconds for the <= 8 points of a robot, where a general hull library costs far more
per call in a loop that runs every tick.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


Point = Sequence[float]


def _hull_list(points: Sequence[Point]) -> list[Point]:
    """Monotone-chain hull on plain floats (the hot path: a few points, every tick)."""
    # Sorted by x rounded to 1e-12 m, then y: feet in a line along y whose x differ by
    # rounding noise must still come in order along the line, or the chain drops a corner.
    pts: list[Point] = sorted(points, key=lambda p: (round(p[0], 12), p[1]))
    if len(pts) <= 2:
        return pts

    def half(seq: list[Point]) -> list[Point]:
        out: list[Point] = []
        for px, py in seq:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (py - ay) - (by - ay) * (px - ax) <= 1e-15:
                    out.pop()
                else:
                    break
            out.append((px, py))
        return out

    return half(pts)[:-1] + half(pts[::-1])[:-1]


def convex_hull(points_xy: ArrayLike) -> Array:
    """Counter-clockwise convex hull (m, 2) of planar points (k, 2); collinear points dropped."""
    pts = np.asarray(points_xy, dtype=float).reshape(-1, 2)
    hull = _hull_list([(float(x), float(y)) for x, y in pts])
    return np.array(hull, dtype=float).reshape(-1, 2)


def _margin_list(px: float, py: float, poly: Sequence[Point]) -> float:
    """:func:`polygon_margin` on plain floats."""
    m = len(poly)
    if m == 0:
        return -math.inf
    if m == 1:
        return -math.hypot(px - poly[0][0], py - poly[0][1])
    if m == 2:
        (ax, ay), (bx, by) = poly
        ex, ey = bx - ax, by - ay
        t = min(max(((px - ax) * ex + (py - ay) * ey) / max(ex * ex + ey * ey, 1e-300), 0.0), 1.0)
        return -math.hypot(px - (ax + t * ex), py - (ay + t * ey))
    inside = math.inf
    for k in range(m):
        ax, ay = poly[k]
        bx, by = poly[(k + 1) % m]
        ex, ey = bx - ax, by - ay
        inside = min(inside, (ex * (py - ay) - ey * (px - ax)) / math.hypot(ex, ey))
    if inside >= 0.0:
        return inside
    # Outside: the true distance to the polygon, measured to the nearest edge segment.
    best = math.inf
    for k in range(m):
        ax, ay = poly[k]
        bx, by = poly[(k + 1) % m]
        ex, ey = bx - ax, by - ay
        t = min(max(((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
        best = min(best, math.hypot(px - (ax + t * ex), py - (ay + t * ey)))
    return -best


def polygon_margin(point_xy: ArrayLike, polygon_ccw: ArrayLike) -> float:
    """Signed distance [m] from a point to the boundary of a convex CCW polygon (+ inside).

    With fewer than three vertices the polygon has no interior and the margin is minus the
    distance to the segment or point (never positive).
    """
    px, py = (float(c) for c in np.asarray(point_xy, dtype=float).reshape(2))
    poly = [(float(x), float(y)) for x, y in np.asarray(polygon_ccw, dtype=float).reshape(-1, 2)]
    return _margin_list(px, py, poly)


_BASIS_CACHE: dict[tuple[float, float, float], Array] = {}
#: Gravity directions whose projection basis is remembered (a tick asks for a few).
_BASIS_CACHE_SIZE = 8


def gravity_basis(gravity: ArrayLike) -> Array:
    """(3, 2) orthonormal basis ``(e1, e2)`` of the plane normal to ``gravity``.

    ``e1 = g x ex`` (or ``g x ey`` when gravity is near x), ``e2 = g x e1``, with ``g`` the
    unit gravity. The last few are remembered: within a tick the margins are judged many
    times under the same gravity. Treat the result as read-only.
    """
    if isinstance(gravity, np.ndarray) and gravity.shape == (3,):
        gx, gy, gz = gravity.tolist()
    else:
        gx, gy, gz = (float(c) for c in np.asarray(gravity, dtype=float).reshape(3))
    key = (gx, gy, gz)
    basis = _BASIS_CACHE.get(key)
    if basis is not None:
        return basis
    norm = (gx * gx + gy * gy + gz * gz) ** 0.5
    gx, gy, gz = gx / norm, gy / norm, gz / norm
    e1 = [0.0, gz, -gy] if abs(gx) < 0.9 else [-gz, 0.0, gx]
    # The squared norm as numpy's dot product computes it (its rounding), then plain floats.
    scale = float(np.sqrt(np.dot(e1, e1)))
    a, b, c = e1[0] / scale, e1[1] / scale, e1[2] / scale
    basis = np.array([[a, gy * c - gz * b], [b, gz * a - gx * c], [c, gx * b - gy * a]])
    basis.flags.writeable = False
    if len(_BASIS_CACHE) >= _BASIS_CACHE_SIZE:
        with contextlib.suppress(KeyError, RuntimeError, StopIteration):  # shared by threads
            del _BASIS_CACHE[next(iter(_BASIS_CACHE))]
    _BASIS_CACHE[key] = basis
    return basis


def static_margin(com: ArrayLike, feet: ArrayLike, gravity: ArrayLike = (0.0, 0.0, -1.0)) -> float:
    """Static stability margin [m] of a centre of mass over supporting feet.

    Args:
        com: (3,) centre of mass, in any frame.
        feet: (k, 3) supporting feet, in the same frame.
        gravity: gravity direction in that frame (need not be unit).
    """
    basis = gravity_basis(gravity)
    f = np.asarray(feet, dtype=float).reshape(-1, 3)
    if len(f) == 0:
        return -np.inf
    cx, cy = (np.asarray(com, dtype=float) @ basis).tolist()
    return _margin_list(cx, cy, _hull_list((f @ basis).tolist()))


def longitudinal_margin(com: ArrayLike, feet: ArrayLike, direction_xy: ArrayLike) -> float:
    """Longitudinal stability margin [m] (McGhee and Frank): along the direction of travel.

    The distance from the centre of mass's vertical projection to the support polygon's
    boundary along the line of travel, the nearer of the front and rear crossings. Outside
    the polygon it is the (negative) static margin.

    Args:
        com: (3,) centre of mass [m], world frame (z up).
        feet: (k, 3) supporting feet [m].
        direction_xy: direction of travel in the ground plane (need not be unit).
    """
    f = np.asarray(feet, dtype=float).reshape(-1, 3)
    hull = convex_hull(f[:, :2])
    p = np.asarray(com, dtype=float)[:2]
    inside = polygon_margin(p, hull)
    if inside < 0.0 or len(hull) < 3:
        return min(inside, 0.0)
    d = np.asarray(direction_xy, dtype=float)
    d = d / np.hypot(*d)
    a = hull
    edge = np.roll(hull, -1, axis=0) - a
    # Solve p + t d = a + s edge for each edge; keep crossings with s in [0, 1].
    denom = d[0] * edge[:, 1] - d[1] * edge[:, 0]
    rel = a - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (rel[:, 0] * edge[:, 1] - rel[:, 1] * edge[:, 0]) / denom
        s = (rel[:, 0] * d[1] - rel[:, 1] * d[0]) / denom
    ok = np.isfinite(t) & (s >= -1e-12) & (s <= 1 + 1e-12)
    front = t[ok & (t >= 0)]
    rear = -t[ok & (t <= 0)]
    return float(min(front.min(initial=np.inf), rear.min(initial=np.inf)))


def energy_margin(com: ArrayLike, feet: ArrayLike) -> float:
    """Normalised energy stability margin [m] (Hirose): the least rise of the centre of mass
    needed to tip the robot over an edge of its support polygon.

    For an edge through feet ``a`` and ``b`` (unit direction ``e``), the centre of mass
    turns about the edge on a circle of radius ``|R|``, ``R`` its offset from the edge line;
    the highest point of that circle is ``|R| sqrt(1 - e_z^2)`` above the line, so the rise is
    ``|R| sqrt(1 - e_z^2) - R_z``. The margin is the least rise over the hull's edges; with the
    centre of mass's projection outside the polygon it is minus the least rise over the edges
    it lies beyond (the robot tips without rising).

    Args:
        com: (3,) centre of mass [m], world frame (z up, gravity along -z).
        feet: (k, 3) supporting feet [m], world frame.
    """
    f = np.asarray(feet, dtype=float).reshape(-1, 3)
    c = np.asarray(com, dtype=float)
    if len(f) < 3:
        return -np.inf
    order = _hull_indices(f[:, :2])
    if len(order) < 3:
        return -np.inf
    a = f[order]
    b = np.roll(a, -1, axis=0)
    e = b - a
    e /= np.linalg.norm(e, axis=1)[:, None]
    r = c - a
    radial = r - np.einsum("ij,ij->i", r, e)[:, None] * e
    rise = np.linalg.norm(radial, axis=1) * np.sqrt(np.clip(1.0 - e[:, 2] ** 2, 0.0, 1.0))
    rise -= radial[:, 2]
    # Which side of each edge the projection lies on (CCW hull: left is inside).
    side = e[:, 0] * (c[1] - a[:, 1]) - e[:, 1] * (c[0] - a[:, 0])
    beyond = side < 0.0
    if beyond.any():
        return -float(np.min(rise[beyond]))
    return float(np.min(rise))


def _hull_indices(points_xy: Array) -> NDArray[np.int64]:
    """Indices of the CCW convex hull of planar points (as :func:`convex_hull`)."""
    hull = convex_hull(points_xy)
    out = []
    for v in hull:
        out.append(int(np.argmin(np.hypot(*(points_xy - v).T))))
    return np.array(out, dtype=np.int64)
