"""The MuJoCo body of an imported robot: its own links, meshes and inertias, our servos.

The description's clean spec (:meth:`freegait.robot.description.Description.spec`) is
attached under the world; then the same names as for a built-in robot are given, so the
simulator and the sensors do not tell the two apart: body ``torso`` (free joint ``root``,
site ``imu``), joints and actuators ``<leg>_q1..q3``, and on each leg's last link a foot
sphere and site ``<leg>_foot`` at the foot point and the touch sole ``<leg>_touch``
(:mod:`freegait.sim.mujoco_robot`). The body's largest colliding geom is named ``torso``
(the simulator's body-on-ground test). Colliding geoms get the robot's collision bits and
contact parameters and are hidden where the link also has a drawn (visual) geom.

Servos: position actuators with the description's effort limit as torque limit (the
default ``torque_limit`` where it gives none), and, where the description gives a speed
limit, joint damping ``effort / velocity`` on top of ``joint_damping``: a DC motor's torque
falls linearly with speed and is gone at the no-load speed, which is what that damping
does at full torque.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from freegait.robot.chain import ChainLeg
from freegait.robot.model import RobotModel
from freegait.sim.mujoco_params import PhysicsParams
from freegait.sim.mujoco_parts import set_contact
from freegait.sim.mujoco_robot import ROBOT_CONAFFINITY, ROBOT_CONTYPE, TORSO, robot_geom

#: Prefix of the attached description's names (those the simulator uses are renamed).
_PREFIX = "robot/"
#: Geom group of colliding geoms that a visual geom of the same link draws instead.
HIDDEN_GROUP = 3


def _colliding(g: mujoco.MjsGeom) -> bool:
    return bool(g.contype or g.conaffinity)


def _style_geoms(child: mujoco.MjSpec, p: PhysicsParams, body_names: set[str]) -> None:
    largest: tuple[float, mujoco.MjsGeom | None] = (-1.0, None)
    for body in child.bodies:
        geoms = list(body.geoms)
        drawn = any(not _colliding(g) for g in geoms)
        for g in geoms:
            g.name = ""
            if not _colliding(g):
                continue
            g.contype, g.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
            set_contact(g, p.friction, p.solref, p.solimp)
            if drawn:
                g.group = HIDDEN_GROUP
            if body.name in body_names:
                size = float(np.prod(np.maximum(np.asarray(g.size, dtype=float), 1e-3)))
                size = size if g.type != mujoco.mjtGeom.mjGEOM_MESH else math.inf
                if size > largest[0]:
                    largest = (size, g)
    if largest[1] is not None:
        largest[1].name = TORSO


def _joints(child: mujoco.MjSpec, leg: ChainLeg, p: PhysicsParams) -> None:
    # The description's elements keep its compiler settings, angles in degrees included.
    unit = 180.0 / math.pi if child.compiler.degree else 1.0
    for k, jname in enumerate(leg.joint_names):
        joint = child.joint(jname)
        joint.name = f"{leg.name}_q{k + 1}"
        joint.range = [leg.q_min[k] * unit, leg.q_max[k] * unit]
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.armature = p.armature
        damping = p.joint_damping
        if math.isfinite(leg.effort[k]) and math.isfinite(leg.velocity[k]):
            damping += float(leg.effort[k] / leg.velocity[k])
        try:  # MuJoCo 4: polynomial coefficients; MuJoCo 3: a scalar
            joint.damping = [damping, 0.0, 0.0]
        except TypeError:
            joint.damping = damping


def _foot(spec: mujoco.MjSpec, leg: ChainLeg, q_ref: np.ndarray, p: PhysicsParams) -> None:
    last = spec.joint(f"{leg.name}_q3").parent
    foot_pos = [float(v) for v in leg.foot]
    g = robot_geom(last, f"{leg.name}_foot", (0.15, 0.15, 0.15, 1), p.friction, p.solref,
                   p.solimp)
    g.type = mujoco.mjtGeom.mjGEOM_SPHERE
    g.size = [p.foot_radius, 0.0, 0.0]
    g.pos = foot_pos
    g.mass = 0.0
    site = last.add_site()
    site.name = f"{leg.name}_foot"
    site.pos = foot_pos
    site.size = [0.002, 0.002, 0.002]
    site.rgba = [0, 0, 0, 0]
    # The sole (mujoco_robot, "Foot sensing"): a disc under the foot, upright in the body
    # frame at the reference pose.
    to_link = leg.last_link_rotation(q_ref).T  # body frame -> last link frame
    r = p.foot_radius
    top = r * math.cos(p.touch_cone)
    half = 0.5 * (1.5 * r - top)
    depth = top + half
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, to_link.ravel())
    touch = last.add_site()
    touch.name = f"{leg.name}_touch"
    touch.type = mujoco.mjtGeom.mjGEOM_CYLINDER
    touch.pos = list(leg.foot - depth * to_link[:, 2])
    touch.quat = list(quat)
    touch.size = [r * math.sin(p.touch_cone), half, 0.0]
    touch.rgba = [0, 0, 0, 0]


def _actuators(spec: mujoco.MjSpec, leg: ChainLeg, p: PhysicsParams) -> None:
    for k in range(3):
        name = f"{leg.name}_q{k + 1}"
        act = spec.add_actuator()
        act.name = name
        act.target = name
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=p.kp, dampratio=p.dampratio)
        act.ctrlrange = [leg.q_min[k], leg.q_max[k]]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        limit = float(leg.effort[k]) if math.isfinite(leg.effort[k]) else p.torque_limit
        act.forcerange = [-limit, limit]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE


def add_imported_robot(spec: mujoco.MjSpec, robot: RobotModel, p: PhysicsParams) -> None:
    """Attach the imported ``robot``'s own body to ``spec`` (module docstring)."""
    child = robot.source.spec()
    root = child.worldbody.first_body()
    group = {root.name}
    group.update(b.name for b in root.find_all(mujoco.mjtObj.mjOBJ_BODY)
                 if _fixed_to(b, root))
    _style_geoms(child, p, group)
    legs = [leg.geometry for leg in robot.legs]
    for leg in legs:
        _joints(child, leg, p)
    root.name = TORSO
    frame = spec.worldbody.add_frame()
    torso = frame.attach_body(root, _PREFIX, "")
    _drop_prefix(spec, legs)
    torso.pos = [0.0, 0.0, robot.standing_height + p.foot_radius]
    torso.add_freejoint().name = "root"
    imu = torso.add_site()
    imu.name = "imu"
    imu.size = [0.005, 0.005, 0.005]
    imu.rgba = [1, 0, 0, 0]
    q_ref, _ = robot.ik(robot.references_in_body)
    for i, leg in enumerate(legs):
        _foot(spec, leg, q_ref[i], p)
        _actuators(spec, leg, p)


def _drop_prefix(spec: mujoco.MjSpec, legs: list[ChainLeg]) -> None:
    """Give the attached body, its ``torso`` geom and the leg joints their plain names."""
    spec.body(_PREFIX + TORSO).name = TORSO
    geom = spec.geom(_PREFIX + TORSO)
    if geom is not None:
        geom.name = TORSO
    for leg in legs:
        for k in range(3):
            spec.joint(f"{_PREFIX}{leg.name}_q{k + 1}").name = f"{leg.name}_q{k + 1}"


def _fixed_to(body: mujoco.MjsBody, root: mujoco.MjsBody) -> bool:
    """Whether ``body`` hangs from ``root`` with no joint in between."""
    b = body
    while b is not None and b.name != root.name:
        if len(b.joints):
            return False
        b = b.parent
    return b is not None
