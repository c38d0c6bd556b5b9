"""Eq. 5 and eq. 7 against finite differences of E under the transforms of eq. 4 and eq. 6."""

import math

import numpy as np
import pytest

from freegait.controller.balance import (
    free_curvature,
    free_gradient,
    free_transform,
    progress_curvature,
    progress_gradient,
    rate_limited_step,
    trajectory_gradient,
)
from freegait.geometry import move_points_planar, rot_x, rot_y, rot_z, transform_points


def error(feet, refs):
    return float(np.sum((feet - refs) ** 2))


def random_stance(seed, n=6):
    rng = np.random.default_rng(seed)
    refs = rng.normal(0, 0.2, (n, 3))
    refs[:, 2] -= 0.1
    feet = refs + rng.normal(0, 0.05, (n, 3))
    return feet, refs


def eq6(feet, radius, crab, z, psi, theta, gamma):
    """q = Tz(z) M(gamma) Ry(theta) Rx(psi) p, M = Rz(a) Ty(r) Rz(gamma) Ty(-r) Rz(-a)."""

    def ty(d):
        t = np.eye(4)
        t[1, 3] = d
        return t

    def rz(a):
        t = np.eye(4)
        t[:3, :3] = rot_z(a)
        return t

    m = rz(crab) @ ty(radius) @ rz(gamma) @ ty(-radius) @ rz(-crab)
    t = np.eye(4)
    t[2, 3] = z
    rest = np.eye(4)
    rest[:3, :3] = rot_y(theta) @ rot_x(psi)
    return transform_points(t @ m @ rest, feet)


@pytest.mark.parametrize("seed", range(5))
def test_eq5_matches_finite_differences(seed):
    feet, refs = random_stance(seed)
    g = free_gradient(feet, refs)
    h = 1e-6
    for k in range(6):
        d = np.zeros(6)
        d[k] = h
        plus = error(transform_points(free_transform(d), feet), refs)
        minus = error(transform_points(free_transform(-d), feet), refs)
        assert g[k] == pytest.approx((plus - minus) / (2 * h), rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize(
    "radius, crab", [(0.5, 0.0), (-0.8, 0.7), (2.0, math.pi / 2), (0.05, -1.0)]
)
def test_eq7_matches_finite_differences(seed, radius, crab):
    feet, refs = random_stance(seed)
    g = trajectory_gradient(feet, refs, radius, crab)
    h = 1e-6
    for k in range(4):
        d = np.zeros(4)
        d[k] = h
        plus = error(eq6(feet, radius, crab, *d), refs)
        minus = error(eq6(feet, radius, crab, *(-d)), refs)
        assert g[k] == pytest.approx((plus - minus) / (2 * h), rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize(
    "twist", [(1.0, 0.0, 0.0), (0.6, 0.8, 0.0), (0.0, 0.0, 3.7), (0.5, 0.2, -1.5)]
)
def test_progress_gradient_matches_finite_differences(seed, twist):
    feet, refs = random_stance(seed)
    g = progress_gradient(feet, refs, twist)
    h = 1e-6

    def moved(u):
        out = feet.copy()
        out[:, :2] = move_points_planar(feet[:, :2], twist, -u)  # the body advances by u
        return out

    fd = (error(moved(h), refs) - error(moved(-h), refs)) / (2 * h)
    assert g == pytest.approx(fd, rel=1e-6, abs=1e-9)
    # Gauss-Newton curvature: |dq/du|^2 summed, twice.
    jac = (moved(h) - moved(-h)) / (2 * h)
    assert progress_curvature(feet, twist) == pytest.approx(2 * np.sum(jac**2), rel=1e-6)


def test_progress_gradient_is_eq7_rescaled():
    """dE/du = -omega * dE/dgamma for the rotation about the same centre."""
    feet, refs = random_stance(7)
    radius, crab = 0.6, 0.4
    norm = math.hypot(radius, 0.3)
    twist = (abs(radius) / norm * math.cos(crab), abs(radius) / norm * math.sin(crab), 1 / norm)
    eq7 = trajectory_gradient(feet, refs, radius, crab)[3]
    assert progress_gradient(feet, refs, twist) == pytest.approx(-twist[2] * eq7)


def test_free_curvature_matches_jacobian():
    feet, _ = random_stance(3)
    h = 1e-6
    curv = free_curvature(feet)
    for k in range(6):
        d = np.zeros(6)
        d[k] = h
        jac = (
            transform_points(free_transform(d), feet) - transform_points(free_transform(-d), feet)
        ) / (2 * h)
        assert curv[k] == pytest.approx(2 * np.sum(jac**2), rel=1e-5)


def test_balanced_pose_has_zero_gradient():
    _, refs = random_stance(2)
    assert np.allclose(free_gradient(refs, refs), 0.0)


def test_rate_limited_step_descends_and_saturates():
    g = np.array([4.0, -0.001])
    h = np.array([2.0, 2.0])
    step = rate_limited_step(g, h, np.array([0.1, 0.1]), gain=1.0)
    assert step[0] == pytest.approx(-0.1)  # saturated: the paper's sign-of-gradient rate
    assert step[1] == pytest.approx(0.0005)  # Newton step near the minimum


def test_newton_descent_converges_to_minimum():
    """Repeated damped steps on a pure translation misfit reach E = 0."""
    feet, refs = random_stance(4)
    feet = refs + np.array([0.03, -0.02, 0.01])
    for _ in range(200):
        g = free_gradient(feet, refs)
        step = rate_limited_step(g, free_curvature(feet), np.full(6, 0.002), gain=0.5)
        feet = transform_points(free_transform(step), feet)
    assert error(feet, refs) < 1e-10
