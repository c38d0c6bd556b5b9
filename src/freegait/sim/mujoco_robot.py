"""The robot in the MuJoCo model: a free-floating body, hinged legs, servos and sensors.

Robot
    A free-floating box ``torso`` (``body_mass``, box inertia from its dimensions) with an
    ``imu`` site at the body-frame origin (``framequat``, ``accelerometer``, ``gyro``). Each
    leg is a chain ``<leg>_coxa -> <leg>_femur -> <leg>_tibia`` of hinge joints
    ``<leg>_q1 .. <leg>_q3`` that reproduce :meth:`RobotModel.fk` exactly:

    * ``q1``: coxa yaw about the body z axis at ``mount_in_body``; the coxa frame is the body
      frame turned by ``mount_yaw`` about z, so its x axis is the leg's rest direction;
    * ``q2``: femur elevation at ``(coxa, 0, 0)`` of the coxa frame about the **-y** axis
      (positive lifts the femur);
    * ``q3``: knee at ``(femur, 0, 0)`` of the femur frame about the **+y** axis (positive
      bends the tibia down), the tibia pointing along its frame's x axis;
    * the foot site ``<leg>_foot`` is at ``(tibia, 0, 0)`` of the tibia frame: the FK point.

    Links are capsules along the link with the leg's link masses (MuJoCo computes the
    capsule inertia from the mass, so each link's centre of mass is at its midpoint, as in
    :meth:`RobotModel.com_in_body`). The foot is a massless sphere of ``foot_radius`` centred
    on the FK point, so a foot standing on the ground has its FK point ``foot_radius`` above
    the surface. A touch sensor ``<leg>_touch`` sums the normal force of the foot's
    contacts in its zone (see "Foot sensing").

Foot sensing
    The touch zone is the *sole*: a flat cylinder under the foot sphere, upright in the body
    frame at the reference pose, holding the points of the sphere within ``touch_cone``
    (0.7 rad, 40°) of the body's -z axis. A MuJoCo touch sensor counts a contact whose
    point (or normal ray) lies in its zone, so the sensor feels load from below but not a
    side push: a foot lowered into a pit that rubs the pit's wall, or that rests on the
    rim with a steeply tilted contact normal, feels nothing and keeps descending until the
    controller refuses the foothold, just as the kinematic simulator refuses a foot over a
    hole. With an omnidirectional zone (a sphere around the foot) the controller took the
    wall of a 4 cm pit for ground and stood with feet 3 cm down inside holes. The zone
    turns with the tibia; over a stroke the tibia pitches by about ±10°, so the effective
    cone is 30-50°, still wider than the 3 cm rough ground's steepest slopes (99 % under
    18°).

Servos
    One position actuator per joint, ``ctrlrange`` = joint limits, with stiffness ``kp``
    [N m/rad] and damping ratio ``dampratio`` (MuJoCo turns it into ``kv`` from the joint's
    inertia at the initial pose), torque limited to ``±torque_limit`` [N m]. Joints have
    ``armature`` [kg m^2] (reflected rotor inertia of a geared hobby servo, ~ 1e-7 kg m^2
    rotor x gear ratio ~ 150 squared) and viscous ``damping`` [N m s/rad]. Defaults
    (``kp = 40``, ``torque_limit = 3``) are those of a mid-size hobby servo (Dynamixel MX-28
    class, 2.5-3 N m stall) and keep a 2-3 kg robot standing on three legs with a sag of a
    few milliradians: the femur of a tripod leg carries about ``(m g / 3) * 0.1 m ≈ 0.8 N m``,
    i.e. 0.02 rad of deflection at ``kp = 40``, well below saturation.

"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco

from freegait.robot.leg import LegGeometry
from freegait.robot.model import RobotModel
from freegait.sim.mujoco_params import PhysicsParams
from freegait.sim.mujoco_parts import set_contact

#: Name of the free-floating body.
TORSO = "torso"

# Collision bits: robot geoms (type 2) touch only terrain geoms (affinity 2), never each other.
ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 1


def _yaw_quat(yaw: float) -> list[float]:
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]



def robot_geom(body: mujoco.MjsBody, name: str, rgba: Sequence[float],
                friction: float, solref: tuple[float, float],
                solimp: tuple[float, float, float]) -> mujoco.MjsGeom:
    g = body.add_geom()
    g.name = name
    g.rgba = list(rgba)
    g.contype, g.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
    set_contact(g, friction, solref, solimp)
    return g



#: Capsule radius [m] and colour (RGBA) of each link.
LINK_RADIUS = {"coxa": 0.012, "femur": 0.010, "tibia": 0.008}
LINK_COLOUR = {"coxa": (0.3, 0.3, 0.3, 1), "femur": (0.75, 0.75, 0.78, 1),
               "tibia": (0.55, 0.55, 0.6, 1)}


@dataclass(frozen=True)
class _Link:
    """One link of a leg chain: its hinge (joint index ``k``, ``axis``) and its capsule."""

    name: str
    k: int
    length: float
    mass: float
    axis: list[float]
    pos: list[float] | None  # None: at the end of the previous link
    quat: list[float]


def _links(leg: LegGeometry) -> tuple[_Link, ...]:
    """Coxa, femur and tibia of ``leg`` (module docstring: the frames that reproduce FK)."""
    level = [1.0, 0.0, 0.0, 0.0]
    return (
        _Link("coxa", 0, leg.coxa, leg.coxa_mass, [0.0, 0.0, 1.0], list(leg.mount_in_body),
              _yaw_quat(leg.mount_yaw)),
        _Link("femur", 1, leg.femur, leg.femur_mass, [0.0, -1.0, 0.0], [leg.coxa, 0.0, 0.0],
              level),
        _Link("tibia", 2, leg.tibia, leg.tibia_mass, [0.0, 1.0, 0.0], None, level),
    )


def add_robot(spec: mujoco.MjSpec, robot: RobotModel, p: PhysicsParams) -> None:
    """Add the robot's body and legs (bodies, hinges, geoms, sites, servos) to ``spec``."""
    torso = _add_torso(spec, robot, p)
    q_ref, _ = robot.ik(robot.references_in_body)
    for index, spec_leg in enumerate(robot.legs):
        leg = spec_leg.geometry
        parent, prev_length = torso, 0.0
        for link in _links(leg):
            parent = _add_link(spec, parent, leg, link, prev_length, p)
            prev_length = link.length
        _add_foot(parent, leg, float(q_ref[index, 1] - q_ref[index, 2]), p)


def _add_torso(spec: mujoco.MjSpec, robot: RobotModel, p: PhysicsParams) -> mujoco.MjsBody:
    """The free-floating body box, its IMU site and a heading marker."""
    torso = spec.worldbody.add_body()
    torso.name = TORSO
    torso.pos = [0.0, 0.0, robot.standing_height + p.foot_radius]
    torso.add_freejoint().name = "root"
    box = robot_geom(torso, TORSO, (0.25, 0.35, 0.55, 1.0), p.friction, p.solref, p.solimp)
    box.type = mujoco.mjtGeom.mjGEOM_BOX
    box.size = [robot.body_length / 2, robot.body_width / 2, robot.body_height / 2]
    box.mass = robot.body_mass
    imu = torso.add_site()
    imu.name = "imu"
    imu.size = [0.005, 0.005, 0.005]
    imu.rgba = [1, 0, 0, 0]
    # A heading marker (visual only): a small box at the front of the body.
    nose = torso.add_geom()
    nose.name = "nose"
    nose.type = mujoco.mjtGeom.mjGEOM_BOX
    nose.size = [0.01, robot.body_width / 4, robot.body_height / 2 + 0.002]
    nose.pos = [robot.body_length / 2 - 0.01, 0.0, 0.0]
    nose.rgba = [0.9, 0.5, 0.1, 1.0]
    nose.contype = nose.conaffinity = 0
    nose.mass = 0.0
    return torso


def _add_link(spec: mujoco.MjSpec, parent: mujoco.MjsBody, leg: LegGeometry, link: _Link,
              prev_length: float, p: PhysicsParams) -> mujoco.MjsBody:
    """The link's body with its hinge, capsule and position servo; returns the body."""
    body = parent.add_body()
    body.name = f"{leg.name}_{link.name}"
    body.pos = link.pos if link.pos is not None else [prev_length, 0.0, 0.0]
    body.quat = link.quat
    joint = _add_hinge(body, leg, link, p)
    g = robot_geom(body, f"{leg.name}_{link.name}", LINK_COLOUR[link.name], p.friction,
                   p.solref, p.solimp)
    g.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    g.fromto = [0.0, 0.0, 0.0, link.length, 0.0, 0.0]
    g.size = [LINK_RADIUS[link.name], 0.0, 0.0]
    g.mass = max(link.mass, 0.0)
    _add_servo(spec, joint.name, leg.q_min[link.k], leg.q_max[link.k], p)
    return body


def _add_hinge(body: mujoco.MjsBody, leg: LegGeometry, link: _Link,
               p: PhysicsParams) -> mujoco.MjsJoint:
    k = link.k
    joint = body.add_joint()
    joint.name = f"{leg.name}_q{k + 1}"
    joint.type = mujoco.mjtJoint.mjJNT_HINGE
    joint.axis = link.axis
    joint.range = [leg.q_min[k], leg.q_max[k]]
    joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
    joint.armature = p.armature
    try:  # MuJoCo 4: polynomial coefficients; MuJoCo 3: a scalar
        joint.damping = [p.joint_damping, 0.0, 0.0]
    except TypeError:
        joint.damping = p.joint_damping
    return joint


def _add_servo(spec: mujoco.MjSpec, joint: str, q_min: float, q_max: float,
               p: PhysicsParams) -> None:
    """A torque-limited position actuator on ``joint`` (module docstring, "Servos")."""
    act = spec.add_actuator()
    act.name = joint
    act.target = joint
    act.trntype = mujoco.mjtTrn.mjTRN_JOINT
    act.set_to_position(kp=p.kp, dampratio=p.dampratio)
    act.ctrlrange = [q_min, q_max]
    act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.forcerange = [-p.torque_limit, p.torque_limit]
    act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE


def _add_foot(tibia: mujoco.MjsBody, leg: LegGeometry, tilt: float, p: PhysicsParams) -> None:
    """The foot sphere, the FK-point site and the touch zone (the sole) at the tibia's end;
    ``tilt`` [rad] is the tibia's pitch at the reference pose."""
    foot = robot_geom(tibia, f"{leg.name}_foot", (0.15, 0.15, 0.15, 1), p.friction,
                      p.solref, p.solimp)
    foot.type = mujoco.mjtGeom.mjGEOM_SPHERE
    foot.size = [p.foot_radius, 0.0, 0.0]
    foot.pos = [leg.tibia, 0.0, 0.0]
    foot.mass = 0.0
    site = tibia.add_site()
    site.name = f"{leg.name}_foot"
    site.pos = [leg.tibia, 0.0, 0.0]
    site.size = [0.002, 0.002, 0.002]
    site.rgba = [0, 0, 0, 0]
    # The touch zone is the sole: a disc under the foot, upright in the body frame at the
    # reference pose, holding the points of the foot sphere within touch_cone of the
    # body's -z (module docstring, "Foot sensing").
    r = p.foot_radius
    top = r * math.cos(p.touch_cone)  # the disc spans 1.5 r .. top below the centre
    half = 0.5 * (1.5 * r - top)
    depth = top + half
    touch = tibia.add_site()
    touch.name = f"{leg.name}_touch"
    touch.type = mujoco.mjtGeom.mjGEOM_CYLINDER
    touch.pos = [leg.tibia - depth * math.sin(tilt), 0.0, -depth * math.cos(tilt)]
    touch.quat = [math.cos(tilt / 2), 0.0, math.sin(tilt / 2), 0.0]
    touch.size = [r * math.sin(p.touch_cone), half, 0.0]
    touch.rgba = [0, 0, 0, 0]


def add_sensors(spec: mujoco.MjSpec, robot: RobotModel) -> None:
    """Add the joint encoders, foot touch sensors and IMU sensors of ``robot`` to ``spec``."""
    for spec_leg in robot.legs:
        name = spec_leg.geometry.name
        for k in range(3):
            s = spec.add_sensor()
            s.name = f"{name}_q{k + 1}_pos"
            s.type = mujoco.mjtSensor.mjSENS_JOINTPOS
            s.objtype = mujoco.mjtObj.mjOBJ_JOINT
            s.objname = f"{name}_q{k + 1}"
    for spec_leg in robot.legs:
        name = spec_leg.geometry.name
        s = spec.add_sensor()
        s.name = f"{name}_touch"
        s.type = mujoco.mjtSensor.mjSENS_TOUCH
        s.objtype = mujoco.mjtObj.mjOBJ_SITE
        s.objname = f"{name}_touch"
    for sname, stype in (("imu_quat", mujoco.mjtSensor.mjSENS_FRAMEQUAT),
                         ("imu_acc", mujoco.mjtSensor.mjSENS_ACCELEROMETER),
                         ("imu_gyro", mujoco.mjtSensor.mjSENS_GYRO)):
        s = spec.add_sensor()
        s.name = sname
        s.type = stype
        s.objtype = mujoco.mjtObj.mjOBJ_SITE
        s.objname = "imu"
