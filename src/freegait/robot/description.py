"""Reading a URDF or MJCF robot description with MuJoCo's own compiler (``mujoco.MjSpec``).

One parser serves both formats, and the model MuJoCo simulates is the model the kinematics
are taken from, so the two cannot disagree (docs/robots.md). This module turns a file into
a clean :class:`mujoco.MjSpec` holding only the robot: one root body at the origin, no
free joint, no actuators, sensors, floor or lights of the file's own, every mesh path
absolute (``package://NAME/...`` looked up from the description's folder), missing meshes
replaced by boxes, and implausible inertias replaced from the geometry
(:mod:`freegait.robot.physics_fix`). Warnings go to stderr, one line each.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from freegait.errors import RobotModelError
from freegait.robot.mujoco_compile import mujoco_warnings
from freegait.robot.physics_fix import fix_inertias, resolve_meshes

if TYPE_CHECKING:
    import mujoco

#: File suffixes read as URDF and as MJCF.
URDF_SUFFIXES = (".urdf",)
MJCF_SUFFIXES = (".xml", ".mjcf")
#: The xacro macro language's XML namespace (ROS descriptions before expansion).
XACRO_NS = "http://www.ros.org/wiki/xacro"


def _err(message: str) -> RobotModelError:
    return RobotModelError("robot.model", message)


def warn(message: str) -> None:
    """One warning line on stderr."""
    print(f"freegait: warning: {message}", file=sys.stderr)


@dataclass(frozen=True)
class Description:
    """A parsed robot description: the source file and its joints' speed limits."""

    path: Path
    name: str
    velocity_limits: dict[str, float]

    def spec(self, *, quiet: bool = True) -> mujoco.MjSpec:
        """A fresh, clean :class:`mujoco.MjSpec` of the robot (module docstring)."""
        return _clean_spec(self.path, warnings=not quiet)


def _read_xml(path: Path) -> ET.Element:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise _err(f"no such robot file: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise _err(f"cannot read robot file {path}: {exc}") from None
    try:
        return ET.fromstring(text)
    except ET.ParseError as exc:
        raise _err(f"{path.name} is not well-formed XML: {exc}") from None


def read_description(path: str | Path) -> Description:
    """Check that ``path`` is a readable URDF or MJCF file and read its speed limits."""
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix == ".xacro":
        raise _err(f"{p.name} is a xacro file; expand it to URDF first "
                   f"(xacro {p.name} > {p.name.removesuffix('.xacro').removesuffix('.urdf')}.urdf)")
    if suffix not in URDF_SUFFIXES + MJCF_SUFFIXES:
        raise _err(f"{p.name}: a robot description must end in .urdf or .xml (MJCF)")
    root = _read_xml(p)
    macro = next((e.tag for e in root.iter() if isinstance(e.tag, str)
                  and e.tag.startswith(f"{{{XACRO_NS}}}")), None)
    if macro is not None:
        raise _err(f"{p.name} holds xacro macros (<xacro:{macro.split('}')[1]}>); expand it "
                   f"to URDF first (xacro {p.name} > expanded.urdf)")
    expected = "robot" if suffix in URDF_SUFFIXES else "mujoco"
    if root.tag != expected:
        kind = "URDF" if expected == "robot" else "MJCF"
        raise _err(f"{p.name}: root element <{root.tag}>, expected <{expected}> ({kind})")
    velocity: dict[str, float] = {}
    if expected == "robot":
        for joint in root.iter("joint"):
            limit = joint.find("limit")
            if limit is not None and limit.get("velocity") is not None:
                try:
                    velocity[joint.get("name", "")] = float(limit.get("velocity", ""))
                except ValueError:
                    raise _err(f"joint {joint.get('name')!r}: limit velocity is not a "
                               "number") from None
    return Description(p, root.get("model", root.get("name", p.stem)) or p.stem, velocity)


#: URDF elements that make a link more than a frame.
_LINK_CONTENT = ("inertial", "visual", "collision")


def _drop_placeholder_roots(robot: ET.Element) -> None:
    """Drop root links that are frames only (``base_footprint``, a ``dummy`` link for KDL):
    no mass, no geometry, and one child fixed to them without roll or pitch. The link they
    hold becomes the root, so the body frame is the body's own link, not a frame on the
    ground under it."""
    while True:
        links = {link.get("name"): link for link in robot.findall("link")}
        joints = robot.findall("joint")
        children = {j.find("child").get("link") for j in joints  # type: ignore[union-attr]
                    if j.find("child") is not None}
        tops = [name for name in links if name not in children]
        if len(tops) != 1:
            return
        top = links[tops[0]]
        below = [j for j in joints if j.find("parent") is not None
                 and j.find("parent").get("link") == tops[0]]  # type: ignore[union-attr]
        if (any(top.find(tag) is not None for tag in _LINK_CONTENT) or len(below) != 1
                or below[0].get("type") != "fixed" or below[0].find("child") is None
                or _tilts(below[0])):
            return
        robot.remove(top)
        robot.remove(below[0])


def _tilts(joint: ET.Element) -> bool:
    """Whether a joint's origin rolls or pitches its child: a root frame that sets which way
    is up is kept (a shift or a yaw of the body under it changes nothing that matters)."""
    origin = joint.find("origin")
    try:
        rpy = [float(v) for v in (origin.get("rpy", "0 0 0") if origin is not None
                                  else "0 0 0").split()]
    except ValueError:
        return True  # MuJoCo's compiler reports the bad number
    return len(rpy) != 3 or abs(rpy[0]) > 1e-9 or abs(rpy[1]) > 1e-9


def _parse(path: Path) -> mujoco.MjSpec:
    import mujoco

    root = _read_xml(path)
    if root.tag == "robot":
        _drop_placeholder_roots(root)
        # Keep the visual meshes (drawn, not colliding) and the fixed links (their frames
        # may be feet); MuJoCo's URDF defaults drop both.
        extra = ET.SubElement(root, "mujoco")
        ET.SubElement(extra, "compiler", {"discardvisual": "false", "fusestatic": "false"})
        text = ET.tostring(root, encoding="unicode")
        try:
            return mujoco.MjSpec.from_string(text)
        except ValueError as exc:
            raise _err(f"{path.name}: {' '.join(str(exc).split())}") from None
    try:
        return mujoco.MjSpec.from_file(str(path))
    except ValueError as exc:
        raise _err(f"{path.name}: {' '.join(str(exc).split())}") from None


def _strip(spec: mujoco.MjSpec, path: Path) -> None:
    """Remove what is not the robot: floor, lights, own actuators, sensors, keyframes."""
    for group in ("actuators", "sensors", "keys", "tendons", "equalities", "pairs",
                  "excludes"):
        for element in list(getattr(spec, group)):
            spec.delete(element)
    world = spec.worldbody
    for element in list(world.geoms) + list(world.lights) + list(world.sites) \
            + list(world.cameras):
        spec.delete(element)
    roots = list(world.bodies)
    if len(roots) != 1:
        names = ", ".join(b.name or "(unnamed)" for b in roots) or "none"
        raise _err(f"{path.name}: {len(roots)} top-level bodies ({names}); expected one "
                   "robot body")
    root = roots[0]
    for joint in list(root.joints):
        spec.delete(joint)  # a free joint of the file's own; the simulator adds its own
    # A free joint deeper down (the robot's base inside a frame-only wrapper body) is the
    # file's own too: without it the base is fixed to the wrapper, which is the body.
    import mujoco

    for joint in list(spec.joints):
        if joint.type == mujoco.mjtJoint.mjJNT_FREE:
            spec.delete(joint)
    root.pos = [0.0, 0.0, 0.0]
    root.quat = [1.0, 0.0, 0.0, 0.0]
    spec.compiler.fusestatic = False


def _clean_spec(path: Path, *, warnings: bool) -> mujoco.MjSpec:
    notes: list[str] = []
    with mujoco_warnings(notes):
        spec = _parse(path)
        _strip(spec, path)
        notes += resolve_meshes(spec, path)
        notes += fix_inertias(spec, path.name)
    if warnings:
        for note in notes:
            warn(f"{path.name}: {note}")
    return spec
