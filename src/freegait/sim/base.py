"""The interface every simulator implements, and the ground truth it reports."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from freegait.controller.types import Action, Sensors
from freegait.robot.model import RobotModel

Array = NDArray[np.float64]


@dataclass(frozen=True)
class GroundTruth:
    """What the simulator knows and the controller does not; for metrics and plots only.

    Attributes:
        time: time [s].
        body_to_world: 4x4 pose of the body frame in the world.
        feet_in_world: (n, 3) foot positions [m].
        contact: (n,) feet bearing on the ground.
        com_in_world: (3,) centre of mass [m].
        stability_margin: signed distance [m] of the centre of mass's vertical projection to
            the edge of the support polygon (negative outside).
        fallen: the robot is falling or has fallen this tick.
        workspace_violation: a supporting foot left its workspace or a target was unreachable.
    """

    time: float
    body_to_world: Array
    feet_in_world: Array
    contact: NDArray[np.bool_]
    com_in_world: Array
    stability_margin: float
    fallen: bool
    workspace_violation: bool


class Simulator(Protocol):
    """A simulated robot on a terrain, stepped at the control period ``dt`` [s]."""

    robot: RobotModel
    dt: float

    def reset(self, feet_in_body: Array) -> None:
        """Place the robot at the origin, facing +x, its feet at ``feet_in_body`` on the ground."""

    def observe(self) -> Sensors:
        """Read the sensors."""

    def apply(self, action: Action) -> None:
        """Send the controller's action to the robot."""

    def step(self) -> None:
        """Advance by one control period ``dt``."""

    def truth(self) -> GroundTruth:
        """The ground truth after the last step."""
