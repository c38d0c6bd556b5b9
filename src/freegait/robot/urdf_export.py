"""A built-in (or TOML) robot written as URDF, so that other tools can load it.

The body is a box link ``body``; each leg is ``<leg>_coxa``, ``<leg>_femur``, ``<leg>_tibia``
on revolute joints ``<leg>_q1..q3`` and a fixed foot link ``<leg>_foot``, with exactly the
frames of :mod:`freegait.robot.leg`: ``q1`` about z at the mount turned by the leg's yaw,
``q2`` about -y at the coxa's end, ``q3`` about +y at the femur's end, the foot at the
tibia's end. Link masses sit at the links' midpoints (as :meth:`RobotModel.com_in_body`
has them), with the inertia of a thin rod. Importing the file gives the same kinematics
(tests: to 1e-9 m). The XML is written with :mod:`xml.etree.ElementTree`.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from freegait.robot.leg import LegGeometry
from freegait.robot.model import RobotModel

#: Torque [N m] and speed [rad/s] limits written for every joint (a hobby servo's).
EFFORT = 3.0
VELOCITY = 6.0
#: Radius [m] of the links' cylinders.
LINK_RADIUS = 0.01


def _f(v: float) -> str:
    return repr(float(v))


def _xyz(v: tuple[float, float, float] | list[float]) -> str:
    return " ".join(_f(x) for x in v)


def _inertial(link: ET.Element, mass: float, com: tuple[float, float, float],
              moments: tuple[float, float, float]) -> None:
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz=_xyz(com), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=_f(mass))
    ixx, iyy, izz = moments
    ET.SubElement(inertial, "inertia", ixx=_f(ixx), iyy=_f(iyy), izz=_f(izz), ixy="0",
                  ixz="0", iyz="0")


def _shape(link: ET.Element, origin: dict[str, str],
           geometry: tuple[str, dict[str, str]]) -> None:
    for kind in ("visual", "collision"):
        element = ET.SubElement(link, kind)
        ET.SubElement(element, "origin", origin)
        geom = ET.SubElement(element, "geometry")
        ET.SubElement(geom, geometry[0], geometry[1])


def _rod_link(robot: ET.Element, name: str, length: float, mass: float) -> None:
    link = ET.SubElement(robot, "link", name=name)
    rod = mass * length**2 / 12.0
    thin = max(0.5 * mass * LINK_RADIUS**2, 1e-9)
    _inertial(link, max(mass, 1e-6), (length / 2, 0.0, 0.0), (thin, rod + thin, rod + thin))
    _shape(link, {"xyz": _xyz((length / 2, 0.0, 0.0)), "rpy": "0 1.5707963267948966 0"},
           ("cylinder", {"radius": _f(LINK_RADIUS), "length": _f(length)}))


def _joint(robot: ET.Element, name: str, parent: str, child: str, xyz: tuple[float, ...],
           rpy: tuple[float, ...], axis: str | None, limits: tuple[float, float] | None) -> None:
    joint = ET.SubElement(robot, "joint", name=name, type="revolute" if axis else "fixed")
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    ET.SubElement(joint, "origin", xyz=_xyz(xyz), rpy=_xyz(rpy))  # type: ignore[arg-type]
    if axis and limits:
        ET.SubElement(joint, "axis", xyz=axis)
        ET.SubElement(joint, "limit", lower=_f(limits[0]), upper=_f(limits[1]),
                      effort=_f(EFFORT), velocity=_f(VELOCITY))


def _leg(robot: ET.Element, leg: LegGeometry) -> None:
    n = leg.name
    links = (("coxa", leg.coxa, leg.coxa_mass), ("femur", leg.femur, leg.femur_mass),
             ("tibia", leg.tibia, leg.tibia_mass))
    for link, length, mass in links:
        _rod_link(robot, f"{n}_{link}", length, mass)
    ET.SubElement(robot, "link", name=f"{n}_foot")
    lim = list(zip(leg.q_min, leg.q_max, strict=True))
    _joint(robot, f"{n}_q1", "body", f"{n}_coxa", leg.mount_in_body, (0.0, 0.0, leg.mount_yaw),
           "0 0 1", lim[0])
    _joint(robot, f"{n}_q2", f"{n}_coxa", f"{n}_femur", (leg.coxa, 0.0, 0.0), (0.0, 0.0, 0.0),
           "0 -1 0", lim[1])
    _joint(robot, f"{n}_q3", f"{n}_femur", f"{n}_tibia", (leg.femur, 0.0, 0.0),
           (0.0, 0.0, 0.0), "0 1 0", lim[2])
    _joint(robot, f"{n}_foot_fixed", f"{n}_tibia", f"{n}_foot", (leg.tibia, 0.0, 0.0),
           (0.0, 0.0, 0.0), None, None)


def robot_to_urdf(robot: RobotModel) -> str:
    """The URDF text of a robot with built-in legs (module docstring)."""
    root = ET.Element("robot", name=robot.name)
    body = ET.SubElement(root, "link", name="body")
    size = (robot.body_length, robot.body_width, robot.body_height)
    a, b, c = (s * s for s in size)
    m = robot.body_mass
    _inertial(body, m, (0.0, 0.0, 0.0), (m * (b + c) / 12, m * (a + c) / 12, m * (a + b) / 12))
    _shape(body, {"xyz": "0 0 0", "rpy": "0 0 0"}, ("box", {"size": _xyz(size)}))
    for spec in robot.legs:
        if not isinstance(spec.geometry, LegGeometry):
            raise TypeError("only robots with built-in legs can be exported")
        _leg(root, spec.geometry)
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_urdf(robot: RobotModel, path: str | Path) -> None:
    """Write :func:`robot_to_urdf` to ``path`` (atomically: a temporary file renamed)."""
    p = Path(path)
    tmp = p.with_name(p.name + ".tmp")
    tmp.write_text(robot_to_urdf(robot), encoding="utf-8")
    tmp.replace(p)
