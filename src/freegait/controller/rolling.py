"""Rolling soles: a supporting foot's target follows its sphere as the sphere rolls.

A foot whose sole is a sphere of radius ``r`` centred on the foot point (the point the
kinematics know) rolls on the ground as its last link turns. Rolling without sliding moves
the sphere's centre over the ground by ``r * (turn x up)``, where ``turn`` is the last
link's rotation vector [rad] and ``up`` the upward vertical. A controller that holds the
centre still in the world instead makes the sphere slide over, or push against, the
ground: over the default hexapod's stroke the centre of a 1 cm sphere rolls 0-7.5 mm,
differently on every leg, so the legs push against each other through the ground and
the body drifts where the odometry cannot see it (docs/mujoco.md, "Path tracking on flat
ground").

Each tick, :meth:`SoleRolling.shift` gives the displacement [m] in the body frame by which
the targets of the supporting feet that sensed the ground through the last tick move, from
the joint increments of that tick (one tick late, a few hundredths of a millimetre at
walking speed). A foot whose sole senses nothing is not rolled: whatever it rests on (a
hole's wall, a rim) is not under it.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from freegait.robot.model import RobotModel

Array = NDArray[np.float64]


class SoleRolling:
    """The rolling of sphere soles of ``radius`` [m] (0: point feet, nothing rolls)."""

    def __init__(self, robot: RobotModel, radius: float) -> None:
        self.robot = robot
        self.radius = float(radius)
        self._joints: Array | None = None  # last tick's joint targets [rad]
        self._rolling: NDArray[np.bool_] | None = None  # feet rolling at that tick
        self._shift: Array | None = None  # displacement due at the next tick [m]

    def reset(self) -> None:
        self._joints = None
        self._rolling = None
        self._shift = None

    def shift(self) -> Array | None:
        """Displacement (n, 3) [m] in the body frame of the rolling feet's centres over the
        last tick, or ``None`` when nothing rolled."""
        return self._shift

    def record(self, joints: Array, rolling: NDArray[np.bool_], up_in_body: Array) -> None:
        """Joint targets (n, 3) [rad] of this tick, the feet that roll (n,: supporting and
        sensing the ground), and the upward unit vector in the body frame; prepares the next
        tick's :meth:`shift`."""
        if self.radius <= 0.0:  # point feet: nothing rolls, nothing to remember
            return
        self._shift = None
        if self._joints is not None and self._rolling is not None:
            both = rolling & self._rolling
            if both.any():
                axes = self.robot.joint_axes(joints)  # (n, joint, xyz)
                turn = np.matmul((joints - self._joints)[:, None, :], axes)[:, 0, :]
                ux, uy, uz = (float(v) for v in up_in_body)
                # turn x up as a product with the cross-product matrix of ``up``.
                cross_up = np.array([[0.0, -uz, uy], [uz, 0.0, -ux], [-uy, ux, 0.0]])
                shift = (self.radius * turn) @ cross_up
                shift[~both] = 0.0
                self._shift = shift
        self._joints = joints.copy()
        self._rolling = rolling.copy()
