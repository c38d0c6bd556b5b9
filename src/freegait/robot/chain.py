"""A leg as a general chain of three revolute joints, as a robot description states it.

Each joint ``k`` sits in its own link frame: the frame is placed on its parent frame by a
fixed transform ``(rotation_k, offset_k)`` (all fixed links in between folded in), and the
joint turns it by ``q_k - q0_k`` about ``axis_k`` through ``anchor_k`` (both in the link's
own frame). The foot is a fixed point of the last link's frame. This is exactly what
MuJoCo's ``mj_kinematics`` computes for a chain of hinges, so the forward kinematics here
agrees with MuJoCo's of the same model to rounding (checked in the tests to 1e-9 m).

Inverse kinematics: a Newton iteration on the 3x3 Jacobian of all legs at once,
started from the first-order step off the reference stance (so it stays on the reference's
branch, knee up or down as in the reference) and stopped at a residual of
:data:`IK_TOLERANCE`; see docs/robots.md for why not a closed form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

#: Foot position residual [m] at which the Newton iteration stops.
IK_TOLERANCE = 1e-11
#: Most Newton steps per call (the reference seed needs 3-5 inside a workspace).
IK_MAX_STEPS = 30
#: Most Newton steps per point in batches (reachability searches): a point not reached by
#: then counts as unreachable.
IK_MAX_STEPS_BATCH = 12
#: Largest joint change [rad] of one Newton step (keeps far targets from jumping branch).
IK_MAX_STEP = 0.5
#: Joint step [rad] after which the iteration stops without evaluating the result.
IK_LAST_STEP = 1e-7
#: Residual [m] under which a target counts as reached.
IK_REACHED = 1e-9


@dataclass(frozen=True)
class ChainLeg:
    """One leg of an imported robot: three revolute joints and a foot point.

    Attributes:
        name: leg name.
        joint_names: names of the three joints in the description, body to foot.
        rotation: (3, 3, 3) fixed rotation of each joint's link frame in its parent frame.
        offset: (3, 3) fixed position [m] of each joint's link frame in its parent frame
            (joint 1's parent is the body frame).
        axis: (3, 3) unit joint axes in their link frames.
        anchor: (3, 3) points [m] on the joint axes, in their link frames.
        q0: (3,) joint angles [rad] at which the link frames are as placed (MuJoCo's qpos0).
        foot: foot point [m] in the last link's frame.
        q_min, q_max: joint limits [rad].
        link_mass: (3,) mass [kg] carried by each joint (its link and fixed children).
        link_com: (3, 3) centre of mass [m] of each moving link, in its link frame.
        effort: (3,) torque limits [N m] (``inf`` where the description gives none).
        velocity: (3,) speed limits [rad/s] (``inf`` where none).
        foot_source: how the foot was found (for the inspection).
    """

    name: str
    joint_names: tuple[str, str, str]
    rotation: Array
    offset: Array
    axis: Array
    anchor: Array
    q0: Array
    foot: Array
    q_min: tuple[float, float, float]
    q_max: tuple[float, float, float]
    link_mass: Array
    link_com: Array
    effort: Array = field(default_factory=lambda: np.full(3, math.inf))
    velocity: Array = field(default_factory=lambda: np.full(3, math.inf))
    foot_source: str = ""

    @property
    def mass(self) -> float:
        return float(np.sum(self.link_mass))

    @property
    def mount_in_body(self) -> tuple[float, float, float]:
        """Position [m] of the coxa joint's anchor in the body frame."""
        p = self.offset[0] + self.rotation[0] @ self.anchor[0]
        return (float(p[0]), float(p[1]), float(p[2]))

    def points(self, q: ArrayLike) -> Array:
        """Anchors of the three joints and the foot [m] in the body frame: (4, 3)."""
        arrays = ChainArrays.from_legs((self,))
        points: Array = arrays.joint_points(np.asarray(q, dtype=float)[None, :])[0]
        return points

    def last_link_rotation(self, q: ArrayLike) -> Array:
        """Rotation (3, 3) of the last link's frame in the body frame at joint angles ``q``."""
        theta = np.asarray(q, dtype=float) - self.q0
        rot = np.eye(3)
        for k in range(3):
            a = self.axis[k]
            kx = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
            turn = np.eye(3) + math.sin(theta[k]) * kx + (1 - math.cos(theta[k])) * kx @ kx
            rot = rot @ self.rotation[k] @ turn
        return rot

    @property
    def link_lengths(self) -> tuple[float, float, float]:
        """Distances [m] coxa anchor -> femur anchor -> knee anchor -> foot at q = q0."""
        pts = self.points(self.q0)
        d = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        return (float(d[0]), float(d[1]), float(d[2]))


#: Above this many stacked matrices, products are written out elementwise (numpy's matmul
#: loops slowly over many 3x3 matrices; for a few its single call is cheaper).
_ELEMENTWISE_ABOVE = 64


def _mm(a: Array, b: Array) -> Array:
    """Stacked matrix products ``a @ b`` (..., i, j) @ (..., j, k)."""
    if a.size + b.size <= 9 * _ELEMENTWISE_ABOVE:
        return a @ b
    return sum(a[..., :, j, None] * b[..., None, j, :] for j in range(a.shape[-1]))  # type: ignore[return-value]


def _mv(m: Array, v: Array) -> Array:
    """Matrix-vector products ``m @ v`` over leading dimensions, elementwise."""
    return m[..., 0] * v[..., 0, None] + m[..., 1] * v[..., 1, None] + m[..., 2] * v[..., 2, None]


def _rodrigues(axis: Array, c: Array, s: Array, v: Array) -> Array:
    """Vectors ``v`` turned by the angle of cosine ``c``, sine ``s`` about unit ``axis``."""
    along = (axis * v).sum(axis=-1, keepdims=True)
    turned: Array = v * c + _cross(axis, v) * s + axis * (along * (1.0 - c))
    return turned


def _cross(a: Array, b: Array) -> Array:
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _solve3(m: Array, b: Array) -> Array:
    """Solutions of ``m x = b`` for 3x3 systems by Cramer's rule (zero where singular)."""
    c0, c1, c2 = m[..., 0], m[..., 1], m[..., 2]
    x12 = _cross(c1, c2)
    det = np.sum(c0 * x12, axis=-1)
    safe = np.where(np.abs(det) > 1e-300, det, np.inf)
    out: Array = np.stack([np.sum(b * x12, axis=-1), np.sum(c0 * _cross(b, c2), axis=-1),
                     np.sum(c0 * _cross(c1, b), axis=-1)], axis=-1) / safe[..., None]
    return out


def _limited(dq: Array) -> Array:
    """A Newton step scaled down so that no joint moves more than :data:`IK_MAX_STEP`."""
    big = np.max(np.abs(dq), axis=-1, keepdims=True)
    step: Array = dq * np.minimum(1.0, IK_MAX_STEP / np.maximum(big, 1e-300))
    return step


@dataclass(frozen=True)
class ChainArrays:
    """The chain legs of a robot as arrays: vectorised FK, Jacobian and IK over all legs."""

    rotation: Array  # (n, 3, 3, 3)
    offset: Array  # (n, 3, 3)
    axis: Array  # (n, 3, 3)
    anchor: Array  # (n, 3, 3)
    q0: Array  # (n, 3)
    foot: Array  # (n, 3)
    q_min: Array  # (n, 3)
    q_max: Array  # (n, 3)
    link_mass: Array  # (n, 3)
    link_com: Array  # (n, 3, 3)
    q_seed: Array | None = None  # (n, 3) IK start: the joints at the reference stance
    feet_seed: Array | None = None  # (n, 3) the feet there
    jac_seed_inv: Array | None = None  # (n, 3, 3) inverse Jacobian there
    # Constants of the kinematics, computed once in __post_init__.
    _eye: Array = field(init=False, repr=False, compare=False)
    _k_t: Array = field(init=False, repr=False, compare=False)
    _k2: Array = field(init=False, repr=False, compare=False)
    _rotation_t: Array = field(init=False, repr=False, compare=False)
    _shift: Array = field(init=False, repr=False, compare=False)
    _points: Array = field(init=False, repr=False, compare=False)
    _dirs: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        ax = self.axis
        z = np.zeros(ax.shape[:-1])
        k = np.stack([np.stack([z, -ax[..., 2], ax[..., 1]], axis=-1),
                      np.stack([ax[..., 2], z, -ax[..., 0]], axis=-1),
                      np.stack([-ax[..., 1], ax[..., 0], z], axis=-1)], axis=-2)
        # Rodrigues: R = I + sin t K + (1 - cos t) K^2; transposed, K^T = -K, (K^2)^T = K^2.
        object.__setattr__(self, "_k_t", -k)
        object.__setattr__(self, "_k2", k @ k)
        object.__setattr__(self, "_eye", np.eye(3))
        object.__setattr__(self, "_rotation_t", np.swapaxes(self.rotation, -1, -2))
        # Where each joint's anchor lands in its parent frame (the turn keeps it in place).
        shift = np.einsum("...kij,...kj->...ki", self.rotation, self.anchor) + self.offset
        object.__setattr__(self, "_shift", shift)
        # The points of :meth:`_stack`, each in its own link frame, and the joint axes.
        points = np.stack([self.foot, self.anchor[..., 2, :], self.link_com[..., 2, :],
                           self.anchor[..., 1, :], self.link_com[..., 1, :],
                           self.anchor[..., 0, :], self.link_com[..., 0, :]], axis=-2)
        object.__setattr__(self, "_points", points)
        object.__setattr__(self, "_dirs", self.axis[..., ::-1, :].copy())

    @classmethod
    def from_legs(cls, legs: tuple[ChainLeg, ...]) -> ChainArrays:
        def stack(attr: str) -> Array:
            return np.array([np.asarray(getattr(leg, attr), dtype=float) for leg in legs])

        return cls(
            rotation=stack("rotation"), offset=stack("offset"), axis=stack("axis"),
            anchor=stack("anchor"), q0=stack("q0"), foot=stack("foot"),
            q_min=stack("q_min"), q_max=stack("q_max"), link_mass=stack("link_mass"),
            link_com=stack("link_com"),
        )

    def seeded(self, feet_in_body: ArrayLike) -> ChainArrays:
        """A copy whose IK starts from the solution for ``feet_in_body`` (the reference)."""
        feet = np.asarray(feet_in_body, dtype=float)
        mid = 0.5 * (self.q_min + self.q_max)
        q, _ = self._newton(feet, mid)
        _, jac = self.fk_jacobian(q)
        return ChainArrays(
            self.rotation, self.offset, self.axis, self.anchor, self.q0, self.foot,
            self.q_min, self.q_max, self.link_mass, self.link_com,
            q_seed=q, feet_seed=self.fk(q), jac_seed_inv=np.linalg.inv(jac).astype(float),
        )

    def _stack(self, q: Array) -> tuple[Array, Array]:
        """Body-frame points (..., 7, 3) and joint axes (..., 3, 3) for joint angles ``q``.

        Points: foot, then the anchor and the link's centre of mass of joints 3, 2, 1; axes
        of joints 3, 2, 1. Each is carried out from its link frame through the joints below
        it, one 3x3 matrix product per joint (few numpy calls: for one robot the calls'
        overhead is the cost).
        """
        shape = q.shape[:-1]
        pts = np.array(np.broadcast_to(self._points, (*shape, 7, 3)))
        dirs = np.array(np.broadcast_to(self._dirs, (*shape, 3, 3)))
        for k, rows, mt in zip((2, 1, 0), (3, 5, 7), self._link_turns(q), strict=True):
            pts[..., :rows, :] = (_mm(pts[..., :rows, :] - self.anchor[..., k, None, :], mt)
                                  + self._shift[..., k, None, :])
            dirs[..., : 3 - k, :] = _mm(dirs[..., : 3 - k, :], mt)
        return pts, dirs

    def _link_turns(self, q: Array) -> list[Array]:
        """``(R_k T_k(q_k))^T`` (..., 3, 3) for joints 3, 2, 1: each joint's fixed frame
        rotation and its turn, transposed, as :meth:`_stack` applies them."""
        theta = q - self.q0
        s, c = np.sin(theta)[..., None, None], np.cos(theta)[..., None, None]
        turn_t = self._eye + s * self._k_t + (1.0 - c) * self._k2  # transposed turns
        return [_mm(turn_t[..., k, :, :], self._rotation_t[..., k, :, :]) for k in (2, 1, 0)]

    def joint_points(self, q: ArrayLike) -> Array:
        """Body-frame positions [m] of the three joint anchors and the foot: (n, 4, 3)."""
        pts, _ = self._stack(np.asarray(q, dtype=float))
        return pts[..., [5, 3, 1, 0], :]

    def fk(self, q: ArrayLike) -> Array:
        """Foot positions (n, 3) [m] in the body frame for joint angles (n, 3) [rad]."""
        pts, _ = self._stack(np.asarray(q, dtype=float))
        return pts[..., 0, :]

    def link_coms(self, q: ArrayLike) -> Array:
        """Centres of mass [m] of the three moving links of each leg: (n, 3, 3)."""
        pts, _ = self._stack(np.asarray(q, dtype=float))
        return pts[..., [6, 4, 2], :]

    def joint_axes(self, q: ArrayLike) -> Array:
        """Unit axes (n, 3 joints, 3) of the three joints in the body frame at angles ``q``."""
        q = np.asarray(q, dtype=float)
        # The axes alone: the link points of the whole stack are not needed.
        dirs = np.array(np.broadcast_to(self._dirs, (*q.shape[:-1], 3, 3)))
        for k, mt in zip((2, 1, 0), self._link_turns(q), strict=True):
            dirs[..., : 3 - k, :] = _mm(dirs[..., : 3 - k, :], mt)
        return dirs[..., [2, 1, 0], :]

    def fk_jacobian(self, q: ArrayLike) -> tuple[Array, Array]:
        """Feet (..., 3) [m] and their Jacobians d foot / d q (..., 3, 3) [m/rad]."""
        pts, dirs = self._stack(np.asarray(q, dtype=float))
        foot = pts[..., 0, :]
        anchors = pts[..., [5, 3, 1], :]  # joints 1, 2, 3
        axes = dirs[..., [2, 1, 0], :]
        cols = _cross(axes, foot[..., None, :] - anchors)  # (..., joint, xyz)
        return foot, np.swapaxes(cols, -1, -2)

    def _newton(self, target: Array, q: Array) -> tuple[Array, Array]:
        if target.ndim > 2:
            return self._newton_batch(target, q)
        residual = np.full(target.shape[:-1], np.inf)
        for _ in range(IK_MAX_STEPS):
            foot, jac = self.fk_jacobian(q)
            err = target - foot
            residual = np.sqrt(np.sum(err * err, axis=-1))
            if np.all(residual < IK_TOLERANCE):
                break
            dq = _limited(_solve3(jac, err))
            q = q + dq
            if np.max(np.abs(dq)) < IK_LAST_STEP:
                # Quadratic convergence: the residual after so small a full step is of the
                # order of its square; no need to evaluate it.
                residual = np.sqrt(np.sum((err - _mv(jac, dq)) ** 2, axis=-1))
                break
        return q, residual

    def _newton_batch(self, target: Array, q: Array) -> tuple[Array, Array]:
        """:meth:`_newton` for many robots' feet, iterating only on those not yet reached."""
        n = self.q0.shape[0]
        flat_t, flat_q = target.reshape(-1, n, 3), q.reshape(-1, n, 3).copy()
        leg = np.broadcast_to(np.arange(n), flat_t.shape[:-1]).ravel()
        t, qq = flat_t.reshape(-1, 3), flat_q.reshape(-1, 3)
        residual = np.full(len(t), np.inf)
        active = np.arange(len(t))
        for _ in range(IK_MAX_STEPS_BATCH):
            sub = self._legs(leg[active])
            foot, jac = sub.fk_jacobian(qq[active])
            err = t[active] - foot
            residual[active] = np.sqrt(np.sum(err * err, axis=-1))
            moving = residual[active] >= IK_TOLERANCE
            active, err, jac = active[moving], err[moving], jac[moving]
            if not len(active):
                break
            qq[active] += _limited(_solve3(jac, err))
        return qq.reshape(q.shape), residual.reshape(target.shape[:-1])

    def _legs(self, index: NDArray[np.int64]) -> ChainArrays:
        """The arrays of legs ``index`` (repeats allowed), as if each were a robot's leg."""
        return ChainArrays(
            self.rotation[index], self.offset[index], self.axis[index], self.anchor[index],
            self.q0[index], self.foot[index], self.q_min[index], self.q_max[index],
            self.link_mass[index], self.link_com[index])

    def ik(self, feet_in_body: ArrayLike) -> tuple[Array, NDArray[np.bool_]]:
        """Joint angles (n, 3) [rad] and reachability flags for feet (n, 3) in the body frame.

        Accepts leading batch dimensions, ``(..., n, 3)``. A foot is reachable when the
        iteration reaches it to :data:`IK_REACHED` within the joint limits; unreachable legs
        get their last iterate, clipped to the limits.
        """
        target = np.asarray(feet_in_body, dtype=float)
        if self.q_seed is None or self.feet_seed is None or self.jac_seed_inv is None:
            q = np.broadcast_to(0.5 * (self.q_min + self.q_max), target.shape).copy()
        else:  # first-order step from the reference stance
            q = self.q_seed + np.einsum("...ij,...j->...i", self.jac_seed_inv,
                                        target - self.feet_seed)
        q, residual = self._newton(target, q)
        tol = 1e-9
        within = ((q >= self.q_min - tol) & (q <= self.q_max + tol)).all(axis=-1)
        ok = within & (residual < IK_REACHED)
        return np.clip(q, self.q_min, self.q_max), ok
