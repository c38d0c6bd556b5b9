"""The kinematic simulator: exact rigid-body stepping with feet fixed where they stand.

Supporting feet stay fixed in the world; the body moves by the rigid motion that carries
the controller's targets for those feet onto them (a Kabsch fit, exact when the targets are
a rigid motion of the feet, as the controller's are); every other foot goes where it is
sent and touches down when it reaches solid ground. A fall is the centre of mass's
vertical projection leaving the support polygon.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from freegait.errors import ConfigError, SimulationError
from freegait.geometry import homogeneous, invert_transform, matrix_to_rpy, transform_points
from freegait.interface import Action, GroundTruth, Sensors
from freegait.robot.model import RobotModel
from freegait.stability import static_margin
from freegait.terrain import Terrain

Array = NDArray[np.float64]

_CONTACT_TOL = 1e-9  # [m]
_WORKSPACE_TOL = 1e-6  # [m] slack before a support foot counts as outside its workspace


class KinematicSimulator:
    """Kinematic simulation of a legged robot on a terrain, stepped every ``control_dt`` [s]."""

    def __init__(self, robot: RobotModel, terrain: Terrain, control_dt: float = 0.01) -> None:
        if not (
            isinstance(control_dt, (int, float)) and np.isfinite(control_dt) and control_dt > 0
        ):
            raise ConfigError("control_dt", f"must be a number > 0 s, got {control_dt!r}")
        self.robot = robot
        self.terrain = terrain
        self.dt = float(control_dt)
        self.foot_radius = 0.0  # point feet: a supporting foot stays where it stands
        self._action: Action | None = None
        self._ready = False

    def reset(self, feet_in_body: Array) -> None:
        """Body level at the origin facing +x, its feet on the ground at ``feet_in_body`` (x, y)."""
        feet = np.asarray(feet_in_body, dtype=float)
        ground = self.terrain.ground_height(feet[:, 0], feet[:, 1])
        if not np.all(np.isfinite(ground)):
            raise SimulationError("the initial stance puts a foot over a hole")
        height = float(np.mean(ground - feet[:, 2]))
        self._body = homogeneous(np.eye(3), (0.0, 0.0, height))
        self._feet = transform_points(self._body, feet)
        self._feet[:, 2] = ground
        self._contact = np.ones(self.robot.n_legs, dtype=bool)
        self._ticks = 0
        self._time = 0.0
        self._violation = False
        self._action = None
        self._yaw_rate = 0.0
        self._refresh()
        self._ready = True

    def _refresh(self) -> None:
        """What observe() and truth() read, computed once per change of the state."""
        self._feet_in_body = transform_points(invert_transform(self._body), self._feet)
        self._roll, self._pitch, _ = matrix_to_rpy(self._body[:3, :3])

    def _check(self) -> None:
        if not self._ready:
            raise SimulationError("call reset() before using the simulator")

    def observe(self) -> Sensors:
        self._check()
        return Sensors(
            time=self._time,
            feet_in_body=self._feet_in_body.copy(),
            contact=self._contact.copy(),
            roll=self._roll,
            pitch=self._pitch,
            yaw_rate=self._yaw_rate,
        )

    def apply(self, action: Action) -> None:
        self._check()
        self._action = action

    def step(self) -> None:
        self._check()
        action = self._action
        if action is not None:
            self._move(action)
        else:
            self._yaw_rate = 0.0
        # Time as a whole number of ticks, so that command switches land on the right tick.
        self._ticks += 1
        self._time = self._ticks * self.dt

    def _move(self, action: Action) -> None:
        targets = np.asarray(action.feet_in_body, dtype=float)
        planted = self._contact & action.stance
        before = self._body
        if np.count_nonzero(planted) >= 3:
            world = self._feet[planted]
            body = targets[planted]
            # Means as numpy.mean computes them (the sum over axis 0 over the count).
            count = len(world)
            wc, bc = np.add.reduce(world, axis=0) / count, np.add.reduce(body, axis=0) / count
            r = _kabsch(world - wc, body - bc)
            self._body = homogeneous(r, wc - r @ bc)
        self._yaw_rate = _yaw_rate(before[:3, :3], self._body[:3, :3], self.dt)
        free = ~planted
        if free.any():
            moved = transform_points(self._body, targets[free])
            ground = self.terrain.ground_height(moved[:, 0], moved[:, 1])
            touching = moved[:, 2] <= ground + _CONTACT_TOL
            moved[:, 2] = np.where(touching, ground, moved[:, 2])
            self._feet[free] = moved
            self._contact[free] = touching
        self._refresh()
        outside = self.robot.workspaces.excess(self._feet_in_body) > _WORKSPACE_TOL
        self._violation = bool(
            (~action.reachable).any() or (outside & self._contact & action.stance).any()
        )

    def body_to_world(self) -> Array:
        """4x4 pose of the body frame in the world."""
        self._check()
        return self._body.copy()

    def truth(self) -> GroundTruth:
        self._check()
        q, _ = self.robot.ik(self._feet_in_body)
        com = transform_points(self._body, self.robot.com_in_body(q))
        margin = static_margin(com, self._feet[self._contact])
        return GroundTruth(
            time=self._time,
            body_to_world=self._body.copy(),
            feet_in_world=self._feet.copy(),
            contact=self._contact.copy(),
            com_in_world=com,
            stability_margin=margin,
            fallen=margin < 0.0,
            workspace_violation=self._violation,
        )


def _kabsch(world: Array, body: Array) -> Array:
    """Rotation R minimising sum |world_i - R body_i|^2 for centred point sets (Kabsch)."""
    u, _, vt = np.linalg.svd(body.T @ world)
    # det(vt.T u.T) is +-1 (orthogonal factors): its sign on plain floats. A proper rotation
    # is that product itself (the identity between the factors changes no value).
    rotation = vt.T @ u.T
    if _det3(rotation.tolist()) > 0.0:
        return rotation
    return vt.T @ np.diag([1.0, 1.0, -1.0]) @ u.T


def _det3(m: list[list[float]]) -> float:
    """Determinant of a 3x3 matrix given as nested lists."""
    (a, b, c), (d, e, f), (g, h, i) = m
    return a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)


def _yaw_rate(before: Array, after: Array, dt: float) -> float:
    """Rate [rad/s] of the rotation ``after @ before.T`` about the world vertical.

    The world-frame rotation vector of the tick's rotation, z component, over ``dt``: exact
    for a rotation at a constant rate about a fixed axis during the tick.
    """
    m = (after @ before.T).tolist()
    cos_angle = min(1.0, max(-1.0, 0.5 * (m[0][0] + m[1][1] + m[2][2] - 1.0)))
    angle = math.acos(cos_angle)
    sine = math.sin(angle)
    # angle / (2 sin angle) -> 1/2 as the rotation vanishes (series below 1e-4 rad).
    scale = 0.5 * (1.0 + angle * angle / 6.0) if angle < 1e-4 else 0.5 * angle / sine
    return scale * (m[1][0] - m[0][1]) / dt
