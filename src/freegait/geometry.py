"""Rotations, rigid transforms and the planar motion about a turning centre.

Planar motions are unit twists ``(v_x, v_y, omega)`` in the body X-Y plane: the body moves
by ``exp(s * twist)`` for a progress ``s`` [m]. The exponential is written with ``sinc``-type
functions so that straight lines (``omega = 0``) and turns on the spot (``v = 0``) are the
same formula, with no singularity at either limit.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def rot_x(angle: float) -> Array:
    """Rotation matrix about x by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> Array:
    """Rotation matrix about y by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> Array:
    """Rotation matrix about z by ``angle`` [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_to_matrix(roll: float, pitch: float, yaw: float) -> Array:
    """``Rz(yaw) Ry(pitch) Rx(roll)``: the body-to-world rotation for Z-Y-X Euler angles [rad]."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def matrix_to_rpy(rotation: ArrayLike) -> tuple[float, float, float]:
    """Inverse of :func:`rpy_to_matrix`: ``(roll, pitch, yaw)`` [rad]."""
    m = np.asarray(rotation, dtype=float)
    sin_pitch = -float(m[2, 0])
    pitch = float(np.arcsin(min(max(sin_pitch, -1.0), 1.0)))
    # Both arctangents in one call (elementwise: the same values as two).
    roll, yaw = np.arctan2((m[2, 1], m[1, 0]), (m[2, 2], m[0, 0])).tolist()
    return roll, pitch, yaw


def wrap_angle(angle: ArrayLike) -> NDArray[np.float64]:
    """Wrap angles [rad] to ``[-pi, pi)``."""
    a = np.asarray(angle, dtype=float)
    out: NDArray[np.float64] = (a + np.pi) % (2.0 * np.pi) - np.pi
    return out


def homogeneous(rotation: ArrayLike, translation: ArrayLike) -> Array:
    """4x4 homogeneous transform from a 3x3 rotation and a translation [m]."""
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def invert_transform(transform: ArrayLike) -> Array:
    """Inverse of a 4x4 rigid transform."""
    t = np.asarray(transform, dtype=float)
    out = np.eye(4)
    out[:3, :3] = t[:3, :3].T
    out[:3, 3] = -t[:3, :3].T @ t[:3, 3]
    return out


def twist_components(twist: ArrayLike) -> tuple[float, float, float]:
    """``(vx, vy, omega)`` of a planar twist as floats."""
    if isinstance(twist, tuple) and len(twist) == 3 and all(type(c) is float for c in twist):
        return twist
    vx, vy, omega = np.asarray(twist, dtype=float).reshape(3)
    return float(vx), float(vy), float(omega)


def transform_points(transform: ArrayLike, points: ArrayLike) -> Array:
    """Apply a 4x4 rigid transform to points of shape (..., 3)."""
    t = np.asarray(transform, dtype=float)
    p = np.asarray(points, dtype=float)
    out: Array = p @ t[:3, :3].T + t[:3, 3]
    return out


def fit_planar_rigid(source_xy: ArrayLike, target_xy: ArrayLike) -> tuple[float, Array]:
    """The planar rigid motion that best maps ``source_xy`` (k, 2) [m] onto ``target_xy``
    (k, 2) [m] in least squares (k >= 2): its rotation angle [rad] and translation (2,) [m],
    so that ``target ~ rot(angle) @ source + translation``."""
    p = np.asarray(source_xy, dtype=float)
    q = np.asarray(target_xy, dtype=float)
    pc, qc = p.mean(axis=0), q.mean(axis=0)
    a, b = p - pc, q - qc
    angle = math.atan2(float(np.sum(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])),
                       float(np.sum(a * b)))
    return angle, qc - rot_z(angle)[:2, :2] @ pc


def _sinc(theta: ArrayLike) -> NDArray[np.float64]:
    """``sin(theta) / theta``, exact at 0."""
    out: NDArray[np.float64] = np.sinc(np.asarray(theta, dtype=float) / np.pi)
    return out


def _cosc(theta: ArrayLike) -> NDArray[np.float64]:
    """``(1 - cos(theta)) / theta``, exact at 0."""
    t = np.asarray(theta, dtype=float)
    out: NDArray[np.float64] = 0.5 * t * _sinc(0.5 * t) ** 2
    return out


def _sinc_float(theta: float) -> float:
    """:func:`_sinc` of one float, by the same operations as ``numpy.sinc``."""
    x = theta / math.pi
    y = math.pi * (x if x != 0.0 else 1.0e-20)
    return math.sin(y) / y


def _cosc_float(theta: float) -> float:
    """:func:`_cosc` of one float, by the same operations."""
    half = _sinc_float(0.5 * theta)
    return 0.5 * theta * half**2  # a float power, as numpy does for its scalar


def planar_exp(twist: ArrayLike, s: float) -> tuple[float, Array]:
    """Planar rigid motion ``exp(s * twist)``.

    Args:
        twist: ``(v_x, v_y, omega)`` in [m/m, m/m, rad/m]: velocity per unit progress.
        s: progress [m].

    Returns:
        ``(angle, translation)``: the rotation angle [rad] and the translation [m] of the
        moved frame's origin, so that a point ``p`` fixed in the moving frame goes to
        ``R(angle) p + translation``.
    """
    vx, vy, omega = twist_components(twist)
    theta = omega * s
    a, b = _sinc_float(theta), _cosc_float(theta)
    # Integral of R(omega*t) v dt for t in [0, s].
    tx = s * (a * vx - b * vy)
    ty = s * (b * vx + a * vy)
    return theta, np.array([tx, ty])


def move_points_planar(points_xy: ArrayLike, twist: ArrayLike, s: float) -> Array:
    """Move points (..., 2) by the planar motion ``exp(s * twist)`` (points fixed in the mover)."""
    theta, t = planar_exp(twist, s)
    c, si = np.cos(theta), np.sin(theta)
    p = np.asarray(points_xy, dtype=float)
    out: Array = np.stack([c * p[..., 0] - si * p[..., 1], si * p[..., 0] + c * p[..., 1]], -1) + t
    return out


def progress_behind(points_xy: ArrayLike, refs_xy: ArrayLike, twist: ArrayLike) -> Array:
    """Progress ``delta`` [m] by which each point lies behind its reference along the motion.

    For a motion ``twist`` of the body, feet fixed on the ground move in the body frame by
    ``exp(-s * twist)``. ``delta`` is the ``s`` that carries the reference's orbit to the point:
    the paper's angle delta measured about the turning centre, in progress units. It is
    continuous through straight lines (``omega = 0``) and spot turns (``v = 0``).
    """
    vx, vy, omega = twist_components(twist)
    p = np.asarray(points_xy, dtype=float)
    r = np.asarray(refs_xy, dtype=float)
    if p.ndim == 2 and r.shape == p.shape and len(p) <= _FEW_POINTS:
        return _progress_behind_few(p.tolist(), r.tolist(), vx, vy, omega)
    # A = omega*(p - o) and B = omega*(r - o) with o = (e_z x v)/omega stay finite as omega -> 0.
    ax, ay = omega * p[..., 0] + vy, omega * p[..., 1] - vx
    bx, by = omega * r[..., 0] + vy, omega * r[..., 1] - vx
    dot = ax * bx + ay * by
    # cross(A, B) / omega, finite at omega = 0.
    c = omega * (p[..., 0] * r[..., 1] - p[..., 1] * r[..., 0]) + (
        vx * (r[..., 0] - p[..., 0]) + vy * (r[..., 1] - p[..., 1])
    )
    if abs(omega) < 1e-12:
        straight: Array = c / dot
        return straight
    behind: Array = np.arctan2(omega * c, dot) / omega
    return behind


#: Up to this many points, :func:`progress_behind` runs on plain floats.
_FEW_POINTS = 16


def _progress_behind_few(
    p: list[list[float]], r: list[list[float]], vx: float, vy: float, omega: float
) -> Array:
    """:func:`progress_behind` of a few points, the same operations on plain floats (only
    the arctangent, whose rounding is numpy's own, is left to numpy)."""
    dots, crosses = [], []
    for (px, py), (rx, ry) in zip(p, r, strict=True):
        ax, ay = omega * px + vy, omega * py - vx
        bx, by = omega * rx + vy, omega * ry - vx
        dots.append(ax * bx + ay * by)
        crosses.append(omega * (px * ry - py * rx) + (vx * (rx - px) + vy * (ry - py)))
    if abs(omega) < 1e-12:
        straight: Array = np.divide(crosses, dots)
        return straight
    behind: Array = np.arctan2([omega * c for c in crosses], dots) / omega
    return behind
