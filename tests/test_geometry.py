import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from freegait.geometry import (
    matrix_to_rpy,
    move_points_planar,
    planar_exp,
    progress_behind,
    rpy_to_matrix,
    wrap_angle,
)

angles = st.floats(-1.2, 1.2)


@given(angles, angles, st.floats(-3.0, 3.0))
def test_rpy_round_trip(roll, pitch, yaw):
    r, p, y = matrix_to_rpy(rpy_to_matrix(roll, pitch, yaw))
    assert r == pytest.approx(roll, abs=1e-9)
    assert p == pytest.approx(pitch, abs=1e-9)
    assert y == pytest.approx(yaw, abs=1e-9)


def test_wrap_angle():
    assert wrap_angle(3 * math.pi) == pytest.approx(-math.pi)
    assert wrap_angle(0.5) == pytest.approx(0.5)


@given(st.floats(-2, 2), st.floats(-2, 2), st.floats(-5, 5), st.floats(-1.5, 1.5))
def test_planar_exp_matches_integration(vx, vy, omega, s):
    """The closed form equals a fine numerical integration of the body's motion."""
    theta, t = planar_exp((vx, vy, omega), s)
    n = 4000
    h = s / n
    x = y = a = 0.0
    for _ in range(n):
        mid = a + 0.5 * h * omega
        x += h * (math.cos(mid) * vx - math.sin(mid) * vy)
        y += h * (math.sin(mid) * vx + math.cos(mid) * vy)
        a += h * omega
    assert theta == pytest.approx(a, abs=1e-9)
    assert t[0] == pytest.approx(x, abs=1e-6)
    assert t[1] == pytest.approx(y, abs=1e-6)


def test_planar_exp_is_rotation_about_turning_centre():
    radius, crab = 0.7, 0.3
    v = np.array([math.cos(crab), math.sin(crab)])
    omega = 1.0 / radius
    centre = radius * np.array([-math.sin(crab), math.cos(crab)])
    moved = move_points_planar(centre, (v[0], v[1], omega), 0.4)
    np.testing.assert_allclose(moved, centre, atol=1e-12)


@given(
    st.floats(-1, 1),
    st.floats(-1, 1),
    st.floats(-4, 4),
    st.floats(-0.1, 0.1),
    st.floats(-0.3, 0.3),
    st.floats(-0.3, 0.3),
)
def test_progress_behind_inverts_the_support_motion(vx, vy, omega, delta, rx, ry):
    if math.hypot(vx, vy) + abs(omega) * 0.3 < 0.2:
        return  # no motion to measure progress along
    ref = np.array([[rx, ry]])
    if math.hypot(vx - omega * ry, vy + omega * rx) < 0.05:
        return  # the reference sits on the turning centre: every delta looks alike
    # A foot fixed on the ground moves in the body frame by exp(-s twist).
    foot = move_points_planar(ref, (vx, vy, omega), -delta)
    got = progress_behind(foot, ref, (vx, vy, omega))
    assert got[0] == pytest.approx(delta, abs=1e-9)


def test_progress_behind_continuous_at_straight_limit():
    ref = np.array([[0.2, 0.1]])
    foot = np.array([[0.15, 0.1]])
    straight = progress_behind(foot, ref, (1.0, 0.0, 0.0))
    nearly = progress_behind(foot, ref, (1.0, 0.0, 1e-7))
    assert straight[0] == pytest.approx(0.05)
    assert nearly[0] == pytest.approx(straight[0], abs=1e-6)
