"""The hot path's shortcuts give exactly the values of the general computations they replace.

Each shortcut (plain floats for a few points, terms computed together, remembered answers)
is compared bit for bit with the general form on random inputs of 3-8 legs, including the
degenerate cases (straight lines, turns on the spot).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from freegait.controller.balance import (
    free_curvature,
    free_gradient,
    posture_terms,
    progress_curvature,
    progress_gradient,
    progress_terms,
)
from freegait.controller.reflexes import median_of_few
from freegait.geometry import _cosc, _cosc_float, _sinc, _sinc_float, progress_behind
from freegait.robot.builtin import builtin_robot
from freegait.stability import gravity_basis, static_margin

RNG_SEEDS = range(5)


def _twists(rng: np.random.Generator) -> list[np.ndarray]:
    t = rng.uniform(-1.0, 1.0, 3)
    return [t, np.array([t[0], t[1], 0.0]), np.array([0.0, 0.0, t[2]])]


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_posture_and_progress_terms_equal_the_general_gradients(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for n in range(3, 9):
        for _ in range(50):
            feet = rng.uniform(-0.3, 0.3, (n, 3))
            refs = rng.uniform(-0.3, 0.3, (n, 3))
            level = feet.copy()
            level[:, 2] = refs[:, 2]
            gradient, curvature = posture_terms(feet, refs[:, 2])
            assert gradient == free_gradient(feet, level)[2:5].tolist()
            assert curvature == free_curvature(feet)[2:5].tolist()
            for twist in _twists(rng):
                tw = (float(twist[0]), float(twist[1]), float(twist[2]))
                slope, curv = progress_terms(feet, refs, tw)
                assert slope == progress_gradient(feet, refs, twist)
                assert curv == progress_curvature(feet, twist)


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_progress_behind_of_a_few_points_equals_the_array_form(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for n in range(1, 9):
        for _ in range(30):
            p = rng.uniform(-0.3, 0.3, (n, 2))
            r = rng.uniform(-0.3, 0.3, (n, 2))
            for twist in _twists(rng):
                few = progress_behind(p, r, twist)
                batched = progress_behind(p[None], r[None], twist)[0]  # the array form
                assert np.array_equal(few, batched)


def test_sinc_and_cosc_on_floats_equal_numpy() -> None:
    rng = np.random.default_rng(0)
    values = np.concatenate([rng.uniform(-10, 10, 3000), rng.uniform(-1e-6, 1e-6, 300),
                             [0.0, -0.0, 1e-300, np.pi, -np.pi]])
    for v in values:
        assert _sinc_float(float(v)) == float(_sinc(v))
        assert _cosc_float(float(v)) == float(_cosc(v))


def _margin_reference(com: np.ndarray, feet: np.ndarray, gravity: np.ndarray) -> float:
    """static_margin's definition: project on a basis normal to gravity, hull, distance."""
    from freegait.stability import convex_hull, polygon_margin

    g = gravity / np.linalg.norm(gravity)
    e1 = np.array([0.0, g[2], -g[1]]) if abs(g[0]) < 0.9 else np.array([-g[2], 0.0, g[0]])
    e1 /= np.sqrt(e1 @ e1)
    e2 = np.cross(g, e1)
    basis = np.stack([e1, e2], axis=1)
    return polygon_margin(com @ basis, convex_hull(feet @ basis))


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_static_margin_with_a_remembered_basis_equals_its_definition(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(200):
        gravity = rng.normal(size=3)
        com = rng.normal(size=3) * 0.05
        feet = rng.normal(size=(int(rng.integers(3, 9)), 3)) * 0.2
        first = static_margin(com, feet, gravity)
        again = static_margin(com, feet, gravity)  # the basis now comes from memory
        assert first == again
        assert first == pytest.approx(_margin_reference(com, feet, gravity), abs=1e-12)
        basis = gravity_basis(gravity)
        assert np.allclose(basis.T @ basis, np.eye(2), atol=1e-12)
        assert np.allclose(basis.T @ gravity, 0.0, atol=1e-12)


def test_remembered_inverse_kinematics_are_fresh_copies_of_the_same_answer() -> None:
    robot = builtin_robot("hexapod")
    feet = robot.references_in_body + 0.01
    q1, ok1 = robot.ik(feet)
    q1[:] = 0.0  # a caller writing into its answer does not change the next one
    q2, ok2 = robot.ik(feet)
    q3, ok3 = robot.leg_arrays.ik(feet)
    assert np.array_equal(q2, q3) and np.array_equal(ok2, ok3) and np.array_equal(ok1, ok3)
    assert np.allclose(robot.fk(q2), feet, atol=1e-12)  # round trip
    assert np.array_equal(robot.fk(q2), robot.leg_arrays.joint_points(q2)[:, 3, :])
    assert np.array_equal(robot.com_of_feet(feet), robot.com_in_body(q2))


def test_math_cosine_and_sine_equal_numpys() -> None:
    """The plain-float rotations (geometry.rot_*, odometry) rely on this."""
    rng = np.random.default_rng(0)
    angles = np.concatenate([rng.uniform(-7.0, 7.0, 20000), [0.0, -0.0, np.pi, 1e-300]])
    assert np.array_equal(np.cos(angles), [math.cos(a) for a in angles.tolist()])
    assert np.array_equal(np.sin(angles), [math.sin(a) for a in angles.tolist()])


def test_plain_float_hypot_equals_numpys() -> None:
    """abs(complex(x, y)) is the C library's hypot, as numpy's hypot."""
    rng = np.random.default_rng(1)
    x, y = rng.normal(size=(2, 20000)) * 10.0 ** rng.uniform(-6, 2, (2, 20000))
    assert np.array_equal(np.hypot(x, y), [abs(complex(a, b)) for a, b in zip(x, y, strict=True)])


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_median_of_a_few_equals_numpys(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for n in range(1, 9):
        for _ in range(200):
            # Height changes of a tick: tiny, of both signs, with ties.
            values = rng.normal(0.0, 1e-4, n)
            if n > 2 and rng.random() < 0.3:
                values[1] = values[0]
            got = median_of_few(values.tolist())
            assert got == float(np.median(values))
            assert math.copysign(1.0, got) == math.copysign(1.0, float(np.median(values)))
