import numpy as np
import pytest
from scipy.spatial import ConvexHull

from freegait.stability import convex_hull, polygon_margin, static_margin

SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)


def test_hull_drops_interior_and_orders_ccw():
    pts = np.vstack([SQUARE, [[0.5, 0.5], [0.2, 0.7]]])
    hull = convex_hull(pts)
    assert len(hull) == 4
    x, y = hull[:, 0], hull[:, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area == pytest.approx(1.0)



def test_feet_in_lines_whose_coordinates_differ_by_rounding_noise_keep_every_corner():
    """Two rows of feet along y = +-0.23 (a rectangle-footed robot walking straight), y off by
    1e-15 m: the margin must equal the one from qhull's hull of the same points. Sorting by
    the noisy coordinate alone dropped a corner in a third of these draws."""
    rng = np.random.default_rng(0)
    com = np.array([0.75, 0.0])
    for _ in range(500):
        x = 0.75 + rng.uniform(-0.2, 0.2, 5)
        y = np.array([0.23, 0.23, -0.23, -0.23, -0.23]) + rng.uniform(-1.0, 1.0, 5) * 1e-15
        feet = np.column_stack([x, y, np.zeros(5)])
        hull = ConvexHull(feet[:, :2])
        want = -np.max(hull.equations[:, :2] @ com + hull.equations[:, 2])
        assert static_margin([*com, 0.1], feet) == pytest.approx(want, abs=1e-9)
        # The four corners (each row's extremes) are vertices; collinear feet are dropped.
        corners = {(float(x[i]), float(y[i])) for row in (y > 0, y < 0)
                   for i in (np.flatnonzero(row)[np.argmin(x[row])],
                             np.flatnonzero(row)[np.argmax(x[row])])}
        assert corners <= {tuple(map(float, v)) for v in convex_hull(feet[:, :2])}


def test_margin_closed_forms():
    hull = convex_hull(SQUARE)
    assert polygon_margin((0.5, 0.5), hull) == pytest.approx(0.5)
    assert polygon_margin((0.2, 0.5), hull) == pytest.approx(0.2)
    assert polygon_margin((1.3, 0.5), hull) == pytest.approx(-0.3)
    assert polygon_margin((1.3, 1.4), hull) == pytest.approx(-0.5)  # to the corner
    assert polygon_margin((0.5, 0.0), convex_hull(SQUARE[:2])) == pytest.approx(0.0)
    assert polygon_margin((0.5, 0.2), convex_hull(SQUARE[:2])) == pytest.approx(-0.2)


def test_static_margin_with_tilted_gravity():
    feet = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    com = np.array([0.5, 0.5, 1.0])
    assert static_margin(com, feet) == pytest.approx(0.5)
    # Gravity tilted in +x by 45 deg carries the COM 1 m along x before it meets the feet.
    g = np.array([1.0, 0.0, -1.0])
    # Independent computation: intersect the gravity line through the COM with z = 0.
    foot_plane_point = com + g * (com[2] / -g[2])
    margin_plane = polygon_margin(foot_plane_point[:2], convex_hull(feet[:, :2]))
    # Projection onto the plane normal to gravity shrinks x distances by cos 45 deg.
    assert static_margin(com, feet, g) == pytest.approx(margin_plane * np.cos(np.pi / 4))


def test_longitudinal_margin_closed_forms():
    from freegait.stability import longitudinal_margin

    feet = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    assert longitudinal_margin((0.3, 0.5, 1.0), feet, (1, 0)) == pytest.approx(0.3)
    assert longitudinal_margin((0.3, 0.2, 1.0), feet, (0, 1)) == pytest.approx(0.2)
    assert longitudinal_margin((0.5, 0.5, 1.0), feet, (1, 1)) == pytest.approx(np.sqrt(0.5))
    # Outside: the (negative) static margin.
    assert longitudinal_margin((1.2, 0.5, 1.0), feet, (1, 0)) == pytest.approx(-0.2)


def brute_force_energy_margin(com, feet):
    """Rotate the centre of mass about each hull edge and find its highest point."""
    hull_xy = convex_hull(feet[:, :2])
    idx = [int(np.argmin(np.hypot(*(feet[:, :2] - v).T))) for v in hull_xy]
    best = np.inf
    angles = np.linspace(0, 2 * np.pi, 20001)
    for a, b in zip(idx, idx[1:] + idx[:1], strict=True):
        e = feet[b] - feet[a]
        e /= np.linalg.norm(e)
        r = com - feet[a]
        # Rodrigues: rotate r about e by each angle; take the highest z reached.
        z = (
            r[2] * np.cos(angles)
            + np.cross(e, r)[2] * np.sin(angles)
            + e[2] * (e @ r) * (1 - np.cos(angles))
        )
        best = min(best, z.max() - r[2])
    return best


def test_energy_margin_against_rotation():
    from freegait.stability import energy_margin

    feet = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    h = 0.4
    assert energy_margin((0.5, 0.5, h), feet) == pytest.approx(np.sqrt(0.25 + h * h) - h)
    rng = np.random.default_rng(5)
    for _ in range(20):
        feet = rng.uniform(-0.3, 0.3, (5, 3)) * np.array([1, 1, 0.2])
        com = np.r_[feet[:, :2].mean(axis=0) * 0.5, 0.15]
        if static_margin(com, feet) <= 0:
            continue
        assert energy_margin(com, feet) == pytest.approx(
            brute_force_energy_margin(com, feet), abs=1e-6
        )
    # Outside the polygon the margin is negative.
    flat = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    assert energy_margin((1.3, 0.5, 0.4), flat) < 0
