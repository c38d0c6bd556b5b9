"""The neutral interface between the controller and whatever runs it.

The controller reads only what a real robot senses (:class:`Sensors`, inside an
:class:`Observation` with the driving command) and writes foot and joint targets
(:class:`Action`). A simulator (or a robot driver) implements :class:`Simulator`; it reports
:class:`GroundTruth` for logging, which the controller never sees. Controller and simulators
both import this module and neither imports the other.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from freegait.command import DrivingCommand
from freegait.robot.model import RobotModel

if TYPE_CHECKING:
    from freegait.terrain.base import Heightfield

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Sensors:
    """One reading of the robot's sensors.

    Attributes:
        time: time [s].
        feet_in_body: (n, 3) foot positions [m] in the body frame (joint encoders through FK).
        contact: (n,) foot contact flags (touch sensors).
        roll, pitch: body attitude [rad] from the IMU (Z-Y-X Euler angles of body to world).
        yaw_rate: body yaw rate [rad/s] about the world vertical from the IMU's gyro
            (``None`` for a simulator or robot that has none).
    """

    time: float
    feet_in_body: Array
    contact: NDArray[np.bool_]
    roll: float
    pitch: float
    yaw_rate: float | None = None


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
    #: Radius [m] of the robot's sphere feet, centred on the foot points (0: point feet).
    foot_radius: float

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

    def body_to_world(self) -> Array:
        """The body's true 4x4 pose in the world now (for measuring instruments, such as
        :class:`~freegait.sim.seen_footholds.GroundTruthFootholds`)."""


class Terrain(Protocol):
    """The ground, as simulators, metrics and plots query it (never the controller).

    Heights are in [m] in the world frame; ``x`` and ``y`` broadcast against each other.
    """

    kind: str
    has_holes: bool
    hole_depth: float

    def surface(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Height [m] of the surface, ignoring holes."""

    def solid(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Whether the ground at ``(x, y)`` can bear a foot."""

    def height(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Height [m] of the ground, hole floors included."""

    def ground_height(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Height [m] where solid, ``-inf`` where a foot would find no support."""

    def heightfield(
        self, x_min: float, x_max: float, y_min: float, y_max: float, resolution: float
    ) -> Heightfield:
        """:meth:`height` sampled on a regular grid of spacing ``resolution`` [m]."""

    def describe(self) -> dict[str, Any]:
        """A JSON-serialisable description (kind and parameters)."""
