import numpy as np
import pytest

from freegait.stability import convex_hull, polygon_margin, static_margin

SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)


def test_hull_drops_interior_and_orders_ccw():
    pts = np.vstack([SQUARE, [[0.5, 0.5], [0.2, 0.7]]])
    hull = convex_hull(pts)
    assert len(hull) == 4
    x, y = hull[:, 0], hull[:, 1]
    area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert area == pytest.approx(1.0)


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
