"""The MuJoCo simulator: the robot model on a terrain heightfield, position-servoed joints.

The controller sees only the sensors (joint encoders through forward kinematics, foot touch
sensors, IMU attitude and gyro); the ground truth (:meth:`MujocoSimulator.truth`) is for
metrics. Its support polygon is made of the feet that bear load through any contact (a foot
pressed against a hole's wall included, which the sole's touch sensor does not feel), held
for :data:`SUPPORT_HOLD` after the load goes so a touch-down bounce is not a loss of support.
The model itself is described in :mod:`freegait.sim.mujoco_model`.

Determinism: MuJoCo is deterministic for a given model, initial state and control sequence
on one machine and build, and nothing here draws random numbers, so two simulators built
with the same arguments and driven by the same actions produce identical trajectories.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from freegait.errors import ConfigError, SimulationError
from freegait.geometry import matrix_to_rpy
from freegait.interface import Action, GroundTruth, Sensors
from freegait.robot.model import RobotModel
from freegait.sim.fall_latch import FallLatch
from freegait.sim.ground_ceiling import GroundCeiling
from freegait.sim.mujoco_model import TERRAIN_GEOM, TORSO, PhysicsParams, build_model
from freegait.sim.mujoco_options import MujocoOptions
from freegait.stability import static_margin

#: A fall ends once the fall test has been false this long [s] (:mod:`freegait.sim.fall_latch`).
FALL_CLEAR_S = 0.5

Array = NDArray[np.float64]


class MujocoSimulator:
    """A :class:`~freegait.interface.Simulator` backed by MuJoCo.

    Args:
        robot: the robot model.
        terrain: the ground (a :class:`~freegait.terrain.Terrain`); sampled into the model's
            heightfield and queried for heights at reset and for the fall test.
        control_dt: control period [s]; a whole multiple of ``physics_dt``.
        options: the ``[mujoco]`` options (:class:`~freegait.sim.mujoco_options.MujocoOptions`,
            defaults when None).
        changes: single options overriding ``options`` (``region=...``), by name.
        params: servo/contact parameters (:class:`~freegait.sim.mujoco_model.PhysicsParams`).
    """

    def __init__(
        self,
        robot: RobotModel,
        terrain: object,
        options: MujocoOptions | None = None,
        *,
        control_dt: float = 0.01,
        params: PhysicsParams | None = None,
        **changes: Any,
    ) -> None:
        opts = (options if options is not None else MujocoOptions()).replace(**changes)
        n_sub = opts.substeps(control_dt, "sim.control_dt")
        self._set_options(opts)
        self.robot = robot
        self.terrain = terrain
        self.dt = float(control_dt)
        self.physics_dt = opts.physics_dt
        self.n_substeps = n_sub
        self.params = params if params is not None else PhysicsParams()
        self.foot_radius = self.params.foot_radius
        self.model = build_model(robot, terrain, region=opts.region, physics_dt=opts.physics_dt,
                                 hfield_resolution=opts.hfield_resolution, params=self.params)
        self.data = mujoco.MjData(self.model)
        self.region = tuple(float(v) for v in opts.region)
        self._index_model()
        self._force = np.zeros(6)
        self._loaded_at = np.full(robot.n_legs, -math.inf)
        self._action: Action | None = None
        self._reset_done = False
        self._yaw_rate = 0.0  # [rad/s] the gyro's mean vertical rate over the last tick

    def _set_options(self, opts: MujocoOptions) -> None:
        """The ``[mujoco]`` options this simulator reads every tick, as attributes."""
        self.options = opts
        self.contact_threshold = opts.contact_threshold
        self.tilt_limit = opts.tilt_limit
        self.collapse_fraction = opts.collapse_fraction
        self.settle_time = opts.settle_time
        self.workspace_tolerance = opts.workspace_tolerance
        self._cos_tilt_limit = math.cos(self.tilt_limit)

    def _index_model(self) -> None:
        """Ids and addresses of the model's bodies, joints, actuators, sensors and sites."""
        m = self.model
        names = self.robot.leg_names
        joints = [f"{n}_q{k + 1}" for n in names for k in range(3)]
        self._torso = m.body(TORSO).id
        self._torso_geom = m.geom(TORSO).id
        self._terrain_geom = m.geom(TERRAIN_GEOM).id
        self._qpos_adr = np.array([m.jnt_qposadr[m.joint(j).id] for j in joints])
        self._qvel_adr = np.array([m.jnt_dofadr[m.joint(j).id] for j in joints])
        self._act = np.array([m.actuator(j).id for j in joints])
        self._jpos_adr = np.array([m.sensor_adr[m.sensor(f"{j}_pos").id] for j in joints])
        self._touch_adr = np.array([m.sensor_adr[m.sensor(f"{n}_touch").id] for n in names])
        self._quat_adr = int(m.sensor_adr[m.sensor("imu_quat").id])
        self._gyro_adr = int(m.sensor_adr[m.sensor("imu_gyro").id])
        self._ceiling = GroundCeiling(m, self._terrain_geom, _box_reach(self.robot))
        self._foot_sites = np.array([m.site(f"{n}_foot").id for n in names])
        # Leg index of each geom that is a foot sphere, -1 for every other geom.
        self._leg_of_geom = np.full(m.ngeom, -1, dtype=np.intp)
        self._leg_of_geom[[m.geom(f"{n}_foot").id for n in names]] = np.arange(len(names))
        self._root_qpos = int(m.jnt_qposadr[m.joint("root").id])

    # ---- Simulator protocol ---------------------------------------------------------------
    def reset(self, feet_in_body: ArrayLike) -> None:
        """Place the robot at the origin facing +x with its feet at ``feet_in_body``.

        The body is level at the height where the lowest-clearance foot sphere just touches
        ``terrain.height`` under it (feet over lower ground hang and land while settling);
        the joints are the IK of ``feet_in_body`` and are held for ``settle_time``, then
        the clock is reset to 0.
        """
        feet = np.asarray(feet_in_body, dtype=float)
        n = self.robot.n_legs
        if feet.shape != (n, 3) or not np.all(np.isfinite(feet)):
            raise ConfigError("reset.feet_in_body", f"must be a finite ({n}, 3) array in m")
        q, ok = self.robot.ik(feet)
        if not np.all(ok):
            bad = [self.robot.leg_names[i] for i in np.flatnonzero(~ok)]
            raise ConfigError("reset.feet_in_body", f"unreachable for legs {', '.join(bad)}")
        ground = np.asarray(self.terrain.height(feet[:, 0], feet[:, 1]), dtype=float)  # type: ignore[attr-defined]
        z = float(np.max(ground - feet[:, 2])) + self.params.foot_radius + 1e-4
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        d.qpos[self._root_qpos:self._root_qpos + 7] = [0.0, 0.0, z, 1.0, 0.0, 0.0, 0.0]
        d.qpos[self._qpos_adr] = q.ravel()
        d.ctrl[self._act] = q.ravel()
        mujoco.mj_forward(m, d)
        for _ in range(round(self.settle_time / self.physics_dt)):
            mujoco.mj_step(m, d)
        d.time = 0.0
        mujoco.mj_forward(m, d)
        self._loaded_at = np.full(self.robot.n_legs, -math.inf)
        self._note_loads()
        self._action = None
        self._yaw_rate = self._vertical_rate()
        self._fall = FallLatch(FALL_CLEAR_S)
        self._fallen = self._fall.update(self.fallen(), 0.0)
        self._reset_done = True

    def observe(self) -> Sensors:
        """Sensor readings: encoders -> FK, touch sensors -> contact, IMU -> roll, pitch and
        the gyro's rate about the world vertical, averaged over the last tick's physics
        steps (docs/mujoco.md, "Sensing and acting")."""
        self._require_reset()
        d = self.data
        q = d.sensordata[self._jpos_adr].reshape(-1, 3)
        touch = d.sensordata[self._touch_adr]
        roll, pitch, _ = matrix_to_rpy(self._imu_attitude().reshape(3, 3))
        return Sensors(
            time=float(d.time),
            feet_in_body=self.robot.fk(q),
            contact=touch > self.contact_threshold,
            roll=roll,
            pitch=pitch,
            yaw_rate=self._yaw_rate,
        )

    def _imu_attitude(self) -> Array:
        """The IMU's attitude matrix (body to world), row-major as 9 numbers."""
        quat = self.data.sensordata[self._quat_adr:self._quat_adr + 4]
        mat = np.empty(9)
        mujoco.mju_quat2Mat(mat, quat / np.linalg.norm(quat))
        return mat

    def _vertical_rate(self) -> float:
        """The gyro's body rates [rad/s] turned to the world vertical by the IMU attitude:
        the third row of the attitude matrix (body to world) dotted with the rates."""
        mat = self._imu_attitude()
        wx, wy, wz = self.data.sensordata[self._gyro_adr:self._gyro_adr + 3].tolist()
        return float(mat[6] * wx + mat[7] * wy + mat[8] * wz)

    def apply(self, action: Action) -> None:
        """Set the servo targets to ``action.joints`` (clipped to the joint limits)."""
        self._require_reset()
        joints = np.asarray(action.joints, dtype=float)
        n = self.robot.n_legs
        if joints.shape != (n, 3) or not np.all(np.isfinite(joints)):
            raise SimulationError(f"action.joints must be a finite ({n}, 3) array, "
                                  f"got shape {joints.shape}")
        self.data.ctrl[self._act] = joints.ravel()
        self._action = action

    def step(self) -> None:
        """Advance ``control_dt``: ``control_dt / physics_dt`` MuJoCo steps."""
        self._require_reset()
        m, d = self.model, self.data
        # The gyro is read at every physics step and averaged over the tick, as an IMU's
        # decimation filter does: one sample per tick aliases the servos' tick-locked ripple
        # into a bias of the yaw (docs/mujoco.md).
        rate = 0.0
        for _ in range(self.n_substeps):
            mujoco.mj_step(m, d)
            rate += self._vertical_rate()
        self._yaw_rate = rate / self.n_substeps
        if not np.all(np.isfinite(d.qpos)):
            raise SimulationError(f"MuJoCo state diverged at t = {d.time:.3f} s")
        self._note_loads()
        self._fallen = self._fall.update(self.fallen(), self.dt)

    def truth(self) -> GroundTruth:
        """Ground truth of the current state."""
        self._require_reset()
        d = self.data
        pose = self.body_to_world()
        feet = d.site_xpos[self._foot_sites].copy()
        contact = self.supporting()
        com = d.subtree_com[self._torso].copy()
        margin = static_margin(com, feet[contact]) if np.any(contact) else -math.inf
        feet_in_body = (feet - pose[:3, 3]) @ pose[:3, :3]
        if self._action is None:
            reachable_ok = True
            stance = contact
        else:
            reachable_ok = bool(np.all(self._action.reachable))
            stance = np.asarray(self._action.stance, dtype=bool)
        inside = self.robot.workspaces.excess(feet_in_body) <= self.workspace_tolerance
        violation = (not reachable_ok) or bool(np.any(stance & ~inside))
        return GroundTruth(
            time=float(d.time),
            body_to_world=pose,
            feet_in_world=feet,
            contact=contact,
            com_in_world=com,
            stability_margin=float(margin),
            fallen=self._fallen,
            workspace_violation=violation,
        )

    # ---- support in the ground truth ------------------------------------------------------
    def foot_loads(self) -> Array:
        """Normal force [N] each foot sphere bears on the terrain now, through any of its
        contacts: the sole, or its side pressed against a hole's wall or rim."""
        m, d = self.model, self.data
        loads = np.zeros(self.robot.n_legs)
        if d.ncon == 0:
            return loads
        geom = d.contact.geom[: d.ncon]
        legs = self._leg_of_geom[geom]
        on_terrain = (geom == self._terrain_geom)[:, ::-1]  # the other geom is the terrain
        leg = np.where(on_terrain & (legs >= 0), legs, -1).max(axis=1)
        for i in np.flatnonzero(leg >= 0).tolist():
            mujoco.mj_contactForce(m, d, i, self._force)
            loads[leg[i]] += self._force[0]
        return loads

    def supporting(self) -> NDArray[np.bool_]:
        """Feet that support the robot in the ground truth: those that carried more than
        ``contact_threshold`` of load at this control tick or at one within the last
        :data:`SUPPORT_HOLD` seconds, so a touch-down bounce is no loss of support."""
        return float(self.data.time) - self._loaded_at <= SUPPORT_HOLD + 1e-9

    def _note_loads(self) -> None:
        loaded = self.foot_loads() > self.contact_threshold
        self._loaded_at[loaded] = float(self.data.time)

    # ---- extras ---------------------------------------------------------------------------
    def body_to_world(self) -> Array:
        """4x4 pose of the body frame in the world."""
        t = np.eye(4)
        t[:3, :3] = self.data.xmat[self._torso].reshape(3, 3)
        t[:3, 3] = self.data.xpos[self._torso]
        return t

    def tilt(self) -> float:
        """Angle [rad] between the body z axis and the world z axis."""
        return float(np.arccos(np.clip(self.data.xmat[self._torso][8], -1.0, 1.0)))

    def body_touches_ground(self) -> bool:
        """Whether the body box is in contact with the terrain."""
        d = self.data
        if d.ncon == 0 or self._box_clear():
            return False
        pairs = d.contact.geom[: d.ncon]
        return bool(np.any(
            ((pairs[:, 0] == self._torso_geom) & (pairs[:, 1] == self._terrain_geom))
            | ((pairs[:, 1] == self._torso_geom) & (pairs[:, 0] == self._terrain_geom))
        ))

    def _box_clear(self) -> bool:
        """Whether the body box's lowest corner is above the highest ground around it."""
        x, y, z = self.data.xpos[self._torso].tolist()
        r = self.data.xmat[self._torso].tolist()
        hx, hy, hz = self.model.geom_size[self._torso_geom].tolist()
        drop = abs(r[6]) * hx + abs(r[7]) * hy + abs(r[8]) * hz
        return z - drop > self._ceiling.at(x, y)

    def fallen(self) -> bool:
        """Body on the ground, tilted beyond ``tilt_limit``, collapsed, or off the region."""
        x, y, z = self.data.xpos[self._torso].tolist()
        x0, x1, y0, y1 = self.region
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            return True
        # tilt > tilt_limit, as the body z axis's vertical component (no arccos per tick)
        tilted = float(self.data.xmat[self._torso][8]) < self._cos_tilt_limit
        return self._collapsed(x, y, z) or tilted or self.body_touches_ground()

    def _collapsed(self, x: float, y: float, z: float) -> bool:
        """Body centre lower than ``collapse_fraction`` of the standing height over the ground.

        The terrain is asked only when the body is that low over the highest ground there is
        (the heightfield's ceiling), which it is almost never while walking.
        """
        low = self.collapse_fraction * self.robot.standing_height
        if z - self._ceiling.at(x, y) >= low:
            return False
        ground = float(np.asarray(self.terrain.height(x, y)))  # type: ignore[attr-defined]
        return z - ground < low

    def joint_positions(self) -> Array:
        """True joint angles (n, 3) [rad]."""
        return self.data.qpos[self._qpos_adr].reshape(-1, 3).copy()

    def state(self) -> Array:
        """The full physical state ``[time, qpos, qvel, act]`` (for determinism checks)."""
        d = self.data
        return np.concatenate([[d.time], d.qpos, d.qvel, d.act])

    def _require_reset(self) -> None:
        if not self._reset_done:
            raise SimulationError("call reset(feet_in_body) before using the simulator")


#: Time [s] a foot still counts as supporting after it last carried load (sampled at the
#: control ticks): longer than a touch-down bounce, shorter than any step's lift-off.
SUPPORT_HOLD = 0.02

def _box_reach(robot: RobotModel) -> float:
    """Horizontal reach [m] of the body box from its centre (half its diagonal)."""
    return 0.5 * math.hypot(robot.body_length, robot.body_width)


__all__ = ["SUPPORT_HOLD", "MujocoSimulator"]
