"""A robot from its URDF or MJCF description: legs, kinematics, masses, feet.

The description is compiled by MuJoCo (:mod:`freegait.robot.description`), the legs found in
the kinematic tree (:mod:`freegait.robot.legs_found`), and each leg's chain read off the
compiled model at its rest pose (``qpos0``) into a :class:`~freegait.robot.chain.ChainLeg`.
The foot is, in this order: a site named ``*foot*``/``*toe*``/``*tip*`` on the last link,
a link of such a name fixed to it, or the far end of the last link's collision geometry
(mesh vertices or primitive surface) from the knee axis.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from freegait.errors import RobotModelError
from freegait.robot.chain import ChainLeg
from freegait.robot.description import Description, read_description
from freegait.robot.legs_found import FoundLeg, find_legs
from freegait.robot.mujoco_compile import compile_spec
from freegait.robot.physics_fix import body_boxes

if TYPE_CHECKING:
    import mujoco

_FOOT_WORDS = ("foot", "toe", "tip")
#: Directions sampled on a primitive geom's surface when looking for its far end.
_DIRS = np.array([[x, y, z] for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1)
                  if (x, y, z) != (0, 0, 0)], dtype=float)


@dataclass(frozen=True)
class ImportedBody:
    """The robot's body as found: mass [kg], centre of mass and bounding box [m]."""

    mass: float
    com: tuple[float, float, float]
    box_lo: tuple[float, float, float]
    box_hi: tuple[float, float, float]
    link_names: tuple[str, ...]


@dataclass(frozen=True)
class Imported:
    """Everything read from a description before a stance is chosen."""

    description: Description
    name: str
    body: ImportedBody
    legs: tuple[ChainLeg, ...]


#: The compiler's lower bound on body masses [kg]; bodies that got it are massless.
_BOUND_MASS = 1e-6


def _masses(model: mujoco.MjModel, bodies: list[int]) -> np.ndarray:
    m = np.array([model.body_mass[b] for b in bodies], dtype=float)
    return np.where(m <= _BOUND_MASS * (1 + 1e-9), 0.0, m)


def _compile(spec: Any, source: str) -> tuple[mujoco.MjModel, mujoco.MjData]:
    import mujoco

    spec.compiler.boundmass = _BOUND_MASS
    spec.compiler.boundinertia = 1e-10
    model = compile_spec(spec, source)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return model, data


def _pose(data: mujoco.MjData, b: int) -> tuple[np.ndarray, np.ndarray]:
    return data.xmat[b].reshape(3, 3).copy(), data.xpos[b].copy()


def _in_frame(data: mujoco.MjData, b: int, world: np.ndarray) -> np.ndarray:
    rot, pos = _pose(data, b)
    return np.asarray((world - pos) @ rot)


def _geom_points(model: mujoco.MjModel, data: mujoco.MjData, g: int) -> np.ndarray:
    """Points [m, world] on a geom's surface: mesh vertices, or samples of a primitive."""
    import mujoco

    kind, size = int(model.geom_type[g]), model.geom_size[g]
    if kind == mujoco.mjtGeom.mjGEOM_MESH:
        mid = int(model.geom_dataid[g])
        adr, num = int(model.mesh_vertadr[mid]), int(model.mesh_vertnum[mid])
        local = model.mesh_vert[adr:adr + num].astype(float)
    else:
        unit = _DIRS / np.linalg.norm(_DIRS, axis=1, keepdims=True)
        if kind == mujoco.mjtGeom.mjGEOM_BOX:
            local = _DIRS * size
        elif kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
            local = unit * size[0] + np.sign(_DIRS[:, 2:3]) * [0.0, 0.0, size[1]]
        elif kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
            local = np.column_stack([unit[:, :2] * size[0], _DIRS[:, 2] * size[1]])
        elif kind == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
            local = unit * size
        else:
            local = unit * size[0]
    return np.asarray(data.geom_xpos[g] + local @ data.geom_xmat[g].reshape(3, 3).T)


def _rigid_below(model: mujoco.MjModel, b: int) -> list[int]:
    """``b`` and the bodies fixed to it below."""
    out = [b]
    for c in range(b + 1, model.nbody):
        if int(model.body_parentid[c]) in out and model.body_jntnum[c] == 0:
            out.append(c)
    return out


def _named_foot(model: mujoco.MjModel, data: mujoco.MjData,
                rigid: list[int]) -> tuple[np.ndarray, str] | None:
    sites = [s for s in range(model.nsite) if int(model.site_bodyid[s]) in rigid]
    for s in sites:
        if any(w in model.site(s).name.lower() for w in _FOOT_WORDS) or len(sites) == 1:
            return data.site_xpos[s].copy(), f"site {model.site(s).name}"
    for b in rigid[1:]:
        if any(w in model.body(b).name.lower() for w in _FOOT_WORDS):
            return data.xpos[b].copy(), f"link {model.body(b).name}"
    return None


def _foot(model: mujoco.MjModel, data: mujoco.MjData, leg: FoundLeg,
          knee: np.ndarray, source: str) -> tuple[np.ndarray, str]:
    """The foot point [m, world at rest] of a leg and how it was found."""
    last = int(model.jnt_bodyid[leg.joints[2]])
    rigid = _rigid_below(model, last)
    named = _named_foot(model, data, rigid)
    if named is not None:
        return named
    best, where = None, ""
    for g in range(model.ngeom):
        if int(model.geom_bodyid[g]) not in rigid:
            continue
        if not (model.geom_contype[g] or model.geom_conaffinity[g]):
            continue
        pts = _geom_points(model, data, g)
        far = pts[np.argmax(np.linalg.norm(pts - knee, axis=1))]
        if best is None or np.linalg.norm(far - knee) > np.linalg.norm(best - knee):
            kind = "mesh " + model.mesh(model.geom_dataid[g]).name \
                if model.geom_dataid[g] >= 0 and model.geom_type[g] == 7 else "geom"
            best, where = far, f"far end of {kind} on link {model.body(last).name}"
    if best is None:
        raise RobotModelError(f"robot.legs.{leg.name}",
                              f"{source}: link {model.body(last).name!r} has no foot site, foot "
                              "link or collision geometry to stand on")
    return best, where


def _links(model: mujoco.MjModel, data: mujoco.MjData,
           bodies: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Mass [kg] carried by each of the three joints and its centre [m] in the joint's frame."""
    mass, com = np.zeros(3), np.zeros((3, 3))
    for k, b in enumerate(bodies):
        nxt = bodies[k + 1] if k < 2 else None
        members = [c for c in _subtree(model, b) if nxt is None or c not in _subtree(model, nxt)]
        m = _masses(model, members)
        mass[k] = m.sum()
        if mass[k] > 0:
            world = (m[:, None] * data.xipos[members]).sum(axis=0) / mass[k]
            com[k] = _in_frame(data, b, world)
    return mass, com


def _subtree(model: mujoco.MjModel, b: int) -> list[int]:
    out = [b]
    for c in range(b + 1, model.nbody):
        if int(model.body_parentid[c]) in out:
            out.append(c)
    return out


def _chain_leg(model: mujoco.MjModel, data: mujoco.MjData, root: int, leg: FoundLeg,
               velocity: dict[str, float], source: str) -> ChainLeg:
    bodies = [int(model.jnt_bodyid[j]) for j in leg.joints]
    rotation, offset = np.zeros((3, 3, 3)), np.zeros((3, 3))
    parent = root
    for k, b in enumerate(bodies):
        rp, pp = _pose(data, parent)
        rb, pb = _pose(data, b)
        rotation[k], offset[k] = rp.T @ rb, rp.T @ (pb - pp)
        parent = b
    joints = [model.joint(j) for j in leg.joints]
    knee = data.xanchor[leg.joints[2]].copy()
    foot, foot_source = _foot(model, data, leg, knee, source)
    mass, com = _links(model, data, bodies)
    names = tuple(j.name for j in joints)
    effort = np.array([model.jnt_actfrcrange[j][1] if model.jnt_actfrclimited[j] else np.inf
                       for j in leg.joints], dtype=float)
    return ChainLeg(
        name=leg.name,
        joint_names=(names[0], names[1], names[2]),
        rotation=rotation,
        offset=offset,
        axis=np.array([model.jnt_axis[j] for j in leg.joints], dtype=float),
        anchor=np.array([model.jnt_pos[j] for j in leg.joints], dtype=float),
        q0=np.array([model.qpos0[model.jnt_qposadr[j]] for j in leg.joints], dtype=float),
        foot=_in_frame(data, bodies[2], foot),
        q_min=tuple(float(model.jnt_range[j][0]) for j in leg.joints),  # type: ignore[arg-type]
        q_max=tuple(float(model.jnt_range[j][1]) for j in leg.joints),  # type: ignore[arg-type]
        link_mass=mass,
        link_com=com,
        effort=np.where(effort > 0, effort, np.inf),
        velocity=np.array([velocity.get(n, np.inf) or np.inf for n in names], dtype=float),
        foot_source=foot_source,
    )


def _body(model: mujoco.MjModel, data: mujoco.MjData, group: set[int]) -> ImportedBody:
    members = sorted(group)
    m = _masses(model, members)
    com = (m[:, None] * data.xipos[members]).sum(axis=0) / max(m.sum(), 1e-12)
    boxes = body_boxes(model) or body_boxes(model, collision_only=False)
    corners = []
    for b in members:
        if b in boxes:
            lo, hi = boxes[b]
            cube = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                             for z in (lo[2], hi[2])])
            rot, pos = _pose(data, b)
            corners.append(pos + cube @ rot.T)
    if corners:
        pts = np.vstack(corners)
        lo, hi = pts.min(axis=0), pts.max(axis=0)
    else:
        lo, hi = np.full(3, -0.01), np.full(3, 0.01)
    def xyz(v: np.ndarray) -> tuple[float, float, float]:
        return (float(v[0]), float(v[1]), float(v[2]))

    return ImportedBody(float(m.sum()), xyz(com), xyz(lo), xyz(hi),
                        tuple(model.body(b).name for b in members))


def read_robot(path: str | Path, *, quiet: bool = False) -> Imported:
    """Read a URDF/MJCF file into legs and a body (warnings on stderr unless ``quiet``)."""
    description = read_description(path)
    source = description.path.name
    spec = description.spec(quiet=quiet)
    model, data = _compile(spec, source)
    root = 1
    group, found, notes = find_legs(model, data, root, source)
    if not quiet:
        for note in notes:
            print(f"freegait: {note}", file=sys.stderr)
    legs = tuple(_chain_leg(model, data, root, f, description.velocity_limits, source)
                 for f in found)
    return Imported(description, spec.modelname or description.path.stem,
                    _body(model, data, group), legs)
