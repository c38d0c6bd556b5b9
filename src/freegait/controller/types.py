"""What the controller reads and writes: the sense/act boundary.

The controller reads only what a real robot senses (:class:`Observation`) and writes foot
targets and joint targets (:class:`Action`). It never reads the terrain or the simulator.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from freegait.command import DrivingCommand

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Sensors:
    """One reading of the robot's sensors.

    Attributes:
        time: time [s].
        feet_in_body: (n, 3) foot positions [m] in the body frame (joint encoders through FK).
        contact: (n,) foot contact flags (touch sensors).
        roll, pitch: body attitude [rad] from the IMU (Z-Y-X Euler angles of body to world).
    """

    time: float
    feet_in_body: Array
    contact: NDArray[np.bool_]
    roll: float
    pitch: float


@dataclass(frozen=True)
class Observation:
    """Sensors plus the driving command in force: everything the controller may read."""

    sensors: Sensors
    command: DrivingCommand

    @property
    def time(self) -> float:
        return self.sensors.time

    @property
    def feet_in_body(self) -> Array:
        return self.sensors.feet_in_body

    @property
    def contact(self) -> NDArray[np.bool_]:
        return self.sensors.contact


@dataclass(frozen=True)
class Action:
    """The controller's output for one tick.

    Attributes:
        feet_in_body: (n, 3) foot targets [m] in the body frame.
        joints: (n, 3) joint targets [rad] from inverse kinematics of ``feet_in_body``.
        reachable: (n,) whether each target is inside the leg's joint limits.
        stance: (n,) legs the controller treats as supporting (fixed on the ground).
    """

    feet_in_body: Array
    joints: Array
    reachable: NDArray[np.bool_]
    stance: NDArray[np.bool_]
