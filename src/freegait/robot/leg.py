"""One 3-DOF leg: coxa yaw, femur pitch, tibia pitch; analytic forward and inverse kinematics.

Leg frame: origin at the coxa joint, x along the leg's rest direction (the mount yaw), z up.
Angles: ``q1`` coxa yaw about z; ``q2`` femur elevation above horizontal (positive up);
``q3`` knee bend between the femur's extension and the tibia (positive bends the tibia
down). In the leg plane the foot is at horizontal distance
``coxa + femur cos q2 + tibia cos(q2 - q3)`` and height ``femur sin q2 + tibia sin(q2 - q3)``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from freegait import validation
from freegait.errors import RobotModelError

Array = NDArray[np.float64]

#: Slack [rad] on the joint limits in the reachability test.
_LIMIT_TOL = 1e-9


#: The validation toolkit's number reader, raising :class:`RobotModelError`.
_real = functools.partial(validation.real, error=RobotModelError)


@dataclass(frozen=True)
class LegGeometry:
    """Geometry, limits and masses of one leg.

    Attributes:
        name: leg name (e.g. ``"L1"``).
        mount_in_body: coxa joint position [m] in the body frame.
        mount_yaw: direction of the leg's rest pose about body z [rad].
        coxa, femur, tibia: link lengths [m].
        q_min, q_max: joint limits ``(q1, q2, q3)`` [rad].
        coxa_mass, femur_mass, tibia_mass: link masses [kg].
    """

    name: str
    mount_in_body: tuple[float, float, float]
    mount_yaw: float
    coxa: float = 0.05
    femur: float = 0.08
    tibia: float = 0.12
    q_min: tuple[float, float, float] = (-1.1, -1.4, 0.0)
    q_max: tuple[float, float, float] = (1.1, 1.4, 2.8)
    coxa_mass: float = 0.03
    femur_mass: float = 0.06
    tibia_mass: float = 0.04

    def __post_init__(self) -> None:
        field = f"legs.{self.name}"
        if len(self.mount_in_body) != 3:
            raise RobotModelError(f"{field}.mount", "must be [x, y, z] in m")
        for k, v in zip("xyz", self.mount_in_body, strict=True):
            _real(v, f"{field}.mount.{k}")
        _real(self.mount_yaw, f"{field}.yaw")
        for attr in ("coxa", "femur", "tibia"):
            _real(getattr(self, attr), f"{field}.{attr}", lo=0.0, lo_open=True)
        for attr in ("coxa_mass", "femur_mass", "tibia_mass"):
            _real(getattr(self, attr), f"{field}.{attr}", lo=0.0, unit="kg")
        for i in range(3):
            _real(self.q_min[i], f"{field}.q_min[{i}]")
            _real(self.q_max[i], f"{field}.q_max[{i}]")
            if not self.q_min[i] < self.q_max[i]:
                raise RobotModelError(f"{field}.q_min", f"joint {i}: q_min must be < q_max")

    @property
    def mass(self) -> float:
        return self.coxa_mass + self.femur_mass + self.tibia_mass


@dataclass(frozen=True)
class LegArrays:
    """The legs of a robot as arrays, for vectorised kinematics over all legs at once."""

    mount: Array  # (n, 3) [m]
    yaw: Array  # (n,) [rad]
    coxa: Array
    femur: Array
    tibia: Array
    q_min: Array  # (n, 3)
    q_max: Array
    _cos_yaw: Array = field(init=False, repr=False, compare=False)
    _sin_yaw: Array = field(init=False, repr=False, compare=False)
    _l2_sq_sum: Array = field(init=False, repr=False, compare=False)
    _l2l3_twice: Array = field(init=False, repr=False, compare=False)
    _q_low: Array = field(init=False, repr=False, compare=False)
    _q_high: Array = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # Constants of the inverse kinematics, computed once.
        object.__setattr__(self, "_cos_yaw", np.cos(self.yaw))
        object.__setattr__(self, "_sin_yaw", np.sin(self.yaw))
        object.__setattr__(self, "_l2_sq_sum", self.femur**2 + self.tibia**2)
        object.__setattr__(self, "_l2l3_twice", 2.0 * self.femur * self.tibia)
        object.__setattr__(self, "_q_low", self.q_min - _LIMIT_TOL)
        object.__setattr__(self, "_q_high", self.q_max + _LIMIT_TOL)

    @classmethod
    def from_legs(cls, legs: tuple[LegGeometry, ...]) -> LegArrays:
        return cls(
            mount=np.array([leg.mount_in_body for leg in legs], dtype=float),
            yaw=np.array([leg.mount_yaw for leg in legs], dtype=float),
            coxa=np.array([leg.coxa for leg in legs], dtype=float),
            femur=np.array([leg.femur for leg in legs], dtype=float),
            tibia=np.array([leg.tibia for leg in legs], dtype=float),
            q_min=np.array([leg.q_min for leg in legs], dtype=float),
            q_max=np.array([leg.q_max for leg in legs], dtype=float),
        )

    def _plane(self, q: ArrayLike) -> tuple[Array, Array, Array, Array, Array, Array]:
        """Heading cosine and sine, and the knee's and foot's distance and height in the
        leg plane [m], for joint angles ``q`` (..., n, 3) [rad]."""
        q = np.asarray(q, dtype=float)
        # The three angles' cosines and sines in one call each (elementwise: the same values).
        angles = np.empty((3, *q.shape[:-1]))
        np.add(self.yaw, q[..., 0], out=angles[0])
        angles[1] = q[..., 1]
        np.subtract(q[..., 1], q[..., 2], out=angles[2])
        (ch, c2, cb), (sh, s2, sb) = np.cos(angles), np.sin(angles)
        rho_knee = self.coxa + self.femur * c2
        z_knee = self.femur * s2
        rho_foot = rho_knee + self.tibia * cb
        z_foot = z_knee + self.tibia * sb
        return ch, sh, rho_knee, z_knee, rho_foot, z_foot

    def joint_points(self, q: ArrayLike) -> Array:
        """Positions in the body frame [m] of coxa joint, femur joint, knee and foot: (n, 4, 3)."""
        ch, sh, rho_knee, z_knee, rho_foot, z_foot = self._plane(q)
        rho = np.empty((*ch.shape, 4))
        rho[..., 0] = 0.0
        rho[..., 1] = self.coxa
        rho[..., 2] = rho_knee
        rho[..., 3] = rho_foot
        pts = np.empty((*ch.shape, 4, 3))
        np.multiply(rho, ch[..., None], out=pts[..., 0])
        np.multiply(rho, sh[..., None], out=pts[..., 1])
        pts[..., :2, 2] = 0.0
        pts[..., 2, 2] = z_knee
        pts[..., 3, 2] = z_foot
        pts += self.mount[:, None, :]
        return pts

    def joint_axes(self, q: ArrayLike) -> Array:
        """Unit axes (n, 3 joints, 3) of the three joints in the body frame at angles ``q``.

        The coxa turns about the body's z axis; the femur and tibia joints about the
        horizontal axis across the leg's plane, the tibia's the other way round (its angle
        ``q[2]`` bends the knee down: the tibia's elevation is ``q[1] - q[2]``)."""
        q = np.asarray(q, dtype=float)
        heading = self.yaw + q[..., 0]
        across = np.stack([np.sin(heading), -np.cos(heading), np.zeros_like(heading)], axis=-1)
        axes = np.empty((*q.shape[:-1], 3, 3))
        axes[..., 0, :] = (0.0, 0.0, 1.0)
        axes[..., 1, :] = across
        axes[..., 2, :] = -across
        return axes

    def fk(self, q: ArrayLike) -> Array:
        """Foot positions in the body frame [m], (n, 3), for joint angles ``q`` (n, 3) [rad].

        Only the foot of each leg is computed (the same operations as :meth:`joint_points`'
        last point, so the same values)."""
        ch, sh, _, _, rho_foot, z_foot = self._plane(q)
        feet = np.empty((*ch.shape, 3))
        np.multiply(rho_foot, ch, out=feet[..., 0])
        np.multiply(rho_foot, sh, out=feet[..., 1])
        feet[..., 2] = z_foot
        feet += self.mount
        return feet

    def ik(self, feet_in_body: ArrayLike) -> tuple[Array, NDArray[np.bool_]]:
        """Joint angles (n, 3) [rad] for foot positions (n, 3) in the body frame.

        Returns the angles and a per-leg flag that is True when the foot is reachable within
        the joint limits (unreachable legs get the nearest angles, clipped, for display only).
        """
        p = np.subtract(feet_in_body, self.mount, dtype=float)
        c, s = self._cos_yaw, self._sin_yaw
        px, py, z = p[:, 0], p[:, 1], p[:, 2]
        x = c * px + s * py
        y = c * py - s * px
        q = np.empty_like(p)
        np.arctan2(y, x, out=q[:, 0])
        rho = np.hypot(x, y) - self.coxa
        cos_q3 = (rho * rho + z * z - self._l2_sq_sum) / self._l2l3_twice
        reachable = np.abs(cos_q3) <= 1.0 + 1e-12
        q3 = np.arccos(np.minimum(np.maximum(cos_q3, -1.0), 1.0), out=q[:, 2])
        tibia = self.tibia
        np.add(np.arctan2(z, rho), np.arctan2(tibia * np.sin(q3), self.femur + tibia * np.cos(q3)),
               out=q[:, 1])
        within = ((q >= self._q_low) & (q <= self._q_high)).all(axis=1)
        return np.minimum(np.maximum(q, self.q_min), self.q_max), reachable & within
