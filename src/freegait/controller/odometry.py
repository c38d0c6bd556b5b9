"""Odometry: the body's planar pose from its own commanded motions, and the commanded path.

The controller senses no position. It integrates the planar (SE(2)) part of every body step
it commands, in an odometry frame fixed to the ground at reset, and measures its deviation
from the commanded path in that frame.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: A unit twist whose linear speed [m per m] exceeds this many times its angular rate
#: [rad per m] counts as straight.
STRAIGHT_SPEED_RATIO = 1e3


def planar_inverse(feet_transform: Array) -> Array:
    """Planar (SE(2)) body motion that a 4x4 feet transform implies: its inverse, yaw and x-y."""
    yaw = np.arctan2(feet_transform[1, 0], feet_transform[0, 0])
    c, s = np.cos(yaw), np.sin(yaw)
    tx, ty = feet_transform[0, 3], feet_transform[1, 3]
    return np.array([[c, s, -(c * tx + s * ty)], [-s, c, -(-s * tx + c * ty)], [0.0, 0.0, 1.0]])


class Odometry:
    """Planar body pose in the odometry frame and the start pose of the current path."""

    def __init__(self) -> None:
        self.pose = np.eye(3)
        self.path_start = np.eye(3)

    def reset(self) -> None:
        self.pose = np.eye(3)
        self.path_start = np.eye(3)

    def start_path(self) -> None:
        """A new command: its path starts at the current pose."""
        self.path_start = self.pose.copy()

    def move(self, feet_transform: Array) -> None:
        """The supporting feet moved by ``feet_transform`` in the body frame."""
        self.pose = self.pose @ planar_inverse(feet_transform)

    def path_deviation(self, twist: Array) -> Array:
        """Body-frame offset [m] (2,) of the body from the closest point of the commanded path.

        The path is the command's arc (or line, or point) from ``path_start``.
        """
        rel = np.linalg.inv(self.path_start) @ self.pose
        p = rel[:2, 2]
        vx, vy, omega = twist
        if abs(omega) * STRAIGHT_SPEED_RATIO < np.hypot(vx, vy):
            direction = np.array([vx, vy]) / np.hypot(vx, vy)
            closest = (p @ direction) * direction
        elif np.hypot(vx, vy) < 1e-9:
            closest = np.zeros(2)
        else:
            centre = np.array([-vy, vx]) / omega
            radial = p - centre
            dist = float(np.hypot(*radial))
            closest = centre + radial * (np.hypot(*centre) / dist) if dist > 1e-12 else p
        deviation: Array = rel[:2, :2].T @ (p - closest)
        return deviation
