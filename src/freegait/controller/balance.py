"""Balance control (paper section 5): gradients of the error E and the body step they drive.

``E = sum_i ||p_i - r_i||^2`` between foot positions ``p`` and references ``r`` in the body
frame. A body motion that keeps the feet on the ground moves every foot by the same rigid
transform ``q_i = T(Omega) p_i``; the gradients below are those of ``E(Q, R)`` at
``Omega = 0``. They are exact and tested against finite differences.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from freegait.geometry import rot_x, rot_y, rot_z, twist_components

Array = NDArray[np.float64]


def free_gradient(feet: ArrayLike, refs: ArrayLike) -> Array:
    """Eq. 5: gradient of E for ``q = Tz Ty Tx Rz(phi) Ry(theta) Rx(psi) p``.

    Returns ``(dE/dx, dE/dy, dE/dz, dE/dpsi, dE/dtheta, dE/dphi)`` in [m, m, m, m^2...]:
    translations in [m], rotations (roll psi, pitch theta, yaw phi) in [m^2/rad].
    """
    p = np.asarray(feet, dtype=float)
    r = np.asarray(refs, dtype=float)
    d = p - r
    out: Array = 2.0 * np.array(
        [
            d[:, 0].sum(),
            d[:, 1].sum(),
            d[:, 2].sum(),
            (r[:, 1] * p[:, 2] - r[:, 2] * p[:, 1]).sum(),
            (r[:, 2] * p[:, 0] - r[:, 0] * p[:, 2]).sum(),
            (r[:, 0] * p[:, 1] - r[:, 1] * p[:, 0]).sum(),
        ]
    )
    return out


def trajectory_gradient(feet: ArrayLike, refs: ArrayLike, radius: float, crab: float) -> Array:
    """Eq. 7: gradient of E for ``q = Tz(z) M_{r,alpha}(gamma) Ry(theta) Rx(psi) p``.

    Returns ``(dE/dz, dE/dpsi, dE/dtheta, dE/dgamma)``, ``gamma`` being the rotation angle
    [rad] of the feet about the turning centre (finite ``radius`` only: the paper's form).
    """
    g = free_gradient(feet, refs)
    dgamma = radius * np.cos(crab) * g[0] + radius * np.sin(crab) * g[1] + g[5]
    return np.array([g[2], g[3], g[4], dgamma])


def progress_gradient(feet: ArrayLike, refs: ArrayLike, twist: ArrayLike) -> float:
    """dE/du when the body advances by progress ``u`` [m] along the unit ``twist``.

    Feet fixed on the ground then move in the body frame by ``exp(-u * twist)``, so this is
    eq. 7 with ``gamma = -omega * u``, written so that straight lines (``omega = 0``) are
    included: ``-(v_x dE/dx + v_y dE/dy + omega dE/dphi)``.
    """
    g = free_gradient(feet, refs)
    vx, vy, omega = twist_components(twist)
    return float(-(vx * g[0] + vy * g[1] + omega * g[5]))


def free_curvature(feet: ArrayLike) -> Array:
    """Gauss-Newton curvatures of E along each DOF of eq. 5 (always positive)."""
    p = np.asarray(feet, dtype=float)
    n = float(len(p))
    x2, y2, z2 = (p**2).sum(axis=0)
    out: Array = 2.0 * np.array([n, n, n, y2 + z2, x2 + z2, x2 + y2]) + 1e-12
    return out


def progress_curvature(feet: ArrayLike, twist: ArrayLike) -> float:
    """Gauss-Newton curvature of E along progress ``u`` (always positive)."""
    p = np.asarray(feet, dtype=float)
    vx, vy, omega = twist_components(twist)
    return float(2.0 * (((vx - omega * p[:, 1]) ** 2 + (vy + omega * p[:, 0]) ** 2).sum()) + 1e-12)


def free_transform(omega6: ArrayLike) -> Array:
    """4x4 transform of eq. 4 for ``Omega = (x, y, z, psi, theta, phi)``."""
    x, y, z, psi, theta, phi = (float(c) for c in np.asarray(omega6, dtype=float).reshape(6))
    t = np.eye(4)
    t[:3, :3] = rot_z(phi) @ rot_y(theta) @ rot_x(psi)
    t[:3, 3] = (x, y, z)
    return t


def rate_limited_step(gradient: Array, curvature: Array, max_step: Array, gain: float) -> Array:
    """Move each DOF down its gradient: a damped Newton step, clipped to ``+-max_step``.

    Far from the minimum this is the paper's constant-rate motion in the sign of the
    gradient; near it the step shrinks in proportion, so the body settles without chatter.
    """
    return np.clip(-gain * gradient / curvature, -max_step, max_step)


def posture_terms(support: Array, ref_z: Array) -> tuple[list[float], list[float]]:
    """Height, roll and pitch entries of :func:`free_gradient` and :func:`free_curvature`
    for feet ``support`` (k, 3) against references under them at heights ``ref_z`` (k,).

    The same values as ``free_gradient(support, level)[2:5]`` and
    ``free_curvature(support)[2:5]`` with ``level`` the feet at the reference heights
    (the same operations on each element; fewer of them).
    """
    p0, p1, p2 = support[:, 0], support[:, 1], support[:, 2]
    rows = np.empty((3, len(support)))
    np.subtract(p2, ref_z, out=rows[0])
    np.subtract(p1 * p2, ref_z * p1, out=rows[1])
    np.subtract(ref_z * p0, p0 * p2, out=rows[2])
    g_z, g_roll, g_pitch = (2.0 * rows.sum(axis=1)).tolist()
    x2, y2, z2 = (support**2).sum(axis=0).tolist()
    n = float(len(support))
    curvature = [2.0 * n + 1e-12, 2.0 * (y2 + z2) + 1e-12, 2.0 * (x2 + z2) + 1e-12]
    return [g_z, g_roll, g_pitch], curvature


def progress_terms(
    feet: Array, refs: Array, twist: tuple[float, float, float]
) -> tuple[float, float]:
    """``(progress_gradient(feet, refs, twist), progress_curvature(feet, twist))``, the same
    values computed together."""
    vx, vy, omega = twist
    p0, p1 = feet[:, 0], feet[:, 1]
    r0, r1 = refs[:, 0], refs[:, 1]
    rows = np.empty((4, len(feet)))
    np.subtract(p0, r0, out=rows[0])
    np.subtract(p1, r1, out=rows[1])
    np.subtract(r0 * p1, r1 * p0, out=rows[2])
    a = vx - omega * p1
    b = vy + omega * p0
    np.add(a * a, b * b, out=rows[3])
    s0, s1, s5, s_curv = rows.sum(axis=1).tolist()
    g0, g1, g5 = 2.0 * s0, 2.0 * s1, 2.0 * s5
    return -(vx * g0 + vy * g1 + omega * g5), 2.0 * s_curv + 1e-12
