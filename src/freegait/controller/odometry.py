"""Odometry: the body's planar pose from its own commanded motions, and the commanded path.

The controller senses no position. It integrates the planar (SE(2)) part of every body step
it commands, in an odometry frame fixed to the ground at reset, and measures its deviation
from the commanded path in that frame.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: A unit twist whose linear speed [m per m] exceeds this many times its angular rate
#: [rad per m] counts as straight.
STRAIGHT_SPEED_RATIO = 1e3


def planar_inverse(feet_transform: Array) -> Array:
    """Planar (SE(2)) body motion that a 4x4 feet transform implies: its inverse, yaw and x-y."""
    yaw = float(np.arctan2(feet_transform[1, 0], feet_transform[0, 0]))
    c, s = math.cos(yaw), math.sin(yaw)  # numpy's values (tests/test_fast_paths.py)
    tx, ty = float(feet_transform[0, 3]), float(feet_transform[1, 3])
    return np.array([[c, s, -(c * tx + s * ty)], [-s, c, -(-s * tx + c * ty)], [0.0, 0.0, 1.0]])


class Odometry:
    """Planar body pose in the odometry frame and the start pose of the current path."""

    def __init__(self) -> None:
        self.pose = np.eye(3)
        self.path_start = np.eye(3)
        self._inverses: dict[bytes, Array] = {}

    def reset(self) -> None:
        self.pose = np.eye(3)
        self.path_start = np.eye(3)

    def _inverse(self, since: Array) -> Array:
        """``inv(since)``, remembered: a path's or a window's start pose is inverted once,
        then reused every tick until it changes."""
        key = since.tobytes()
        inverse = self._inverses.get(key)
        if inverse is None:
            if len(self._inverses) >= 4:
                del self._inverses[next(iter(self._inverses))]
            inverse = np.asarray(np.linalg.inv(since), dtype=np.float64)
            self._inverses[key] = inverse
        return inverse

    def start_path(self) -> None:
        """A new command: its path starts at the current pose."""
        self.path_start = self.pose.copy()

    def move(self, feet_transform: Array, measured_yaw: float | None = None) -> None:
        """The supporting feet moved by ``feet_transform`` in the body frame.

        ``measured_yaw`` [rad], the gyro's yaw change over the tick, replaces the commanded
        one: feet that slip turn the body without the controller commanding it.
        """
        step = planar_inverse(feet_transform)
        if measured_yaw is not None:
            c, s = math.cos(measured_yaw), math.sin(measured_yaw)
            step[:2, :2] = ((c, -s), (s, c))
        self.pose = self.pose @ step

    @property
    def yaw(self) -> float:
        """Body yaw [rad] in the odometry frame."""
        return float(np.arctan2(self.pose[1, 0], self.pose[0, 0]))

    def body_to_odometry_xy(self, points_xy: Array) -> Array:
        """Body-frame points (k, 2) [m] in the odometry frame."""
        out: Array = points_xy @ self.pose[:2, :2].T + self.pose[:2, 2]
        return out

    def odometry_to_body_xy(self, points_xy: Array) -> Array:
        """Odometry-frame points (k, 2) [m] in the body frame."""
        out: Array = (points_xy - self.pose[:2, 2]) @ self.pose[:2, :2]
        return out

    def progress(self, since: Array, length: float) -> float:
        """Planar displacement [m] plus ``length`` x |yaw change| since the pose ``since``."""
        rel = (self._inverse(since) @ self.pose).tolist()
        return abs(complex(rel[0][2], rel[1][2])) + length * abs(
            float(np.arctan2(rel[1][0], rel[0][0]))
        )

    def path_deviation(self, twist: Array) -> tuple[Array, float]:
        """Offset of the body from the closest point of the commanded path.

        The path is the command's arc (or line, or point) from ``path_start``. Returns the
        body-frame offset [m] (2,) and the heading error [rad] (body yaw minus the path's
        heading there; 0 for a turn on the spot, which asks for no heading).
        """
        rel = self._inverse(self.path_start) @ self.pose
        p = rel[:2, 2]
        vx, vy, omega = (float(v) for v in twist)
        yaw = float(np.arctan2(rel[1, 0], rel[0, 0]))
        heading_error = 0.0
        speed = abs(complex(vx, vy))  # hypot
        if abs(omega) * STRAIGHT_SPEED_RATIO < speed:
            direction = np.array([vx, vy]) / speed
            closest = (p @ direction) * direction
            heading_error = yaw
        elif speed < 1e-9:
            closest = np.zeros(2)
        else:
            centre = np.array([-vy, vx]) / omega
            radial = p - centre
            dist = float(np.hypot(*radial))
            closest = centre + radial * (np.hypot(*centre) / dist) if dist > 1e-12 else p
            swept = np.arctan2(-centre[0] * radial[1] + centre[1] * radial[0], -centre @ radial)
            heading_error = yaw - float(swept)
        deviation: Array = rel[:2, :2].T @ (p - closest)
        wrapped = (heading_error + np.pi) % (2.0 * np.pi) - np.pi
        return deviation, float(wrapped)
