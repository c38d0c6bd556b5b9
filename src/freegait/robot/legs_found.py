"""Finding the body and the legs in the kinematic tree of a compiled description.

The body is the root link with every link fixed to it. A leg is a subtree hanging from the
body by a joint; its chain runs from the body to the leaf reached through the most joints
(the deepest leaf among ties), fixed links in between allowed. Each chain must hold exactly
three hinge joints with limits. The leg is named after what its joints' names share
(``j_c1_rf``, ``j_thigh_rf``, ``j_tibia_rf`` -> ``rf``), else after its leaf link.

A branch that is not such a chain and is far shorter than the legs (less than
:data:`NOT_A_LEG_SHARE` of their median length, from its first joint to its farthest link
frame) is not a leg but a sensor mount, a head or a gripper: it is left out, with one note.
A branch as long as the legs is a leg that is wrong, and an error.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from freegait.errors import RobotModelError

if TYPE_CHECKING:
    import mujoco

_SEPARATORS = "_-. :/"
#: A branch that is not a leg's chain is left out when it is shorter than this share of the
#: legs' median length.
NOT_A_LEG_SHARE = 0.3


@dataclass(frozen=True)
class FoundLeg:
    """One leg's chain: body ids from the first moving link to the leaf, and joint ids."""

    name: str
    bodies: tuple[int, ...]
    joints: tuple[int, int, int]


def body_group(model: mujoco.MjModel, root: int) -> set[int]:
    """Ids of ``root`` and every body fixed to it (no joint in between)."""
    group = {root}
    for b in range(root + 1, model.nbody):
        if int(model.body_parentid[b]) in group and model.body_jntnum[b] == 0:
            group.add(b)
    return group


def _children(model: mujoco.MjModel) -> dict[int, list[int]]:
    out: dict[int, list[int]] = {}
    for b in range(1, model.nbody):
        out.setdefault(int(model.body_parentid[b]), []).append(b)
    return out


def _chains(model: mujoco.MjModel, start: int, kids: dict[int, list[int]]) -> list[int]:
    """The path of body ids from ``start`` to its leaf through the most joints."""
    best: list[int] = [start]
    best_key = (-1, -1)

    def walk(path: list[int], joints: int) -> None:
        nonlocal best, best_key
        b = path[-1]
        if not kids.get(b):
            key = (joints, len(path))
            if key > best_key:
                best, best_key = list(path), key
            return
        for c in kids[b]:
            walk([*path, c], joints + int(model.body_jntnum[c]))

    walk([start], int(model.body_jntnum[start]))
    return best


_GENERIC = {"j", "jnt", "joint"}


def _tokens(name: str) -> list[str]:
    for sep in _SEPARATORS[1:]:
        name = name.replace(sep, _SEPARATORS[0])
    return [t for t in name.split(_SEPARATORS[0]) if t]


def _common_head(lists: list[list[str]]) -> list[str]:
    head = []
    for column in zip(*lists, strict=False):
        if len(set(column)) != 1:
            break
        head.append(column[0])
    return head


def _affix_name(names: list[str]) -> str:
    """The name tokens every joint name starts or ends with, generic ones dropped."""
    tokens = [_tokens(n) for n in names]
    head = [t for t in _common_head(tokens) if t.lower() not in _GENERIC]
    tail = _common_head([t[::-1] for t in tokens])[::-1]
    tail = [t for t in tail if t.lower() not in _GENERIC]
    return "_".join(head + tail)


def _check_joints(model: mujoco.MjModel, leg: str, joints: list[int], path_names: str) -> None:
    import mujoco

    kinds = {mujoco.mjtJoint.mjJNT_SLIDE: "prismatic", mujoco.mjtJoint.mjJNT_BALL: "a ball joint",
             mujoco.mjtJoint.mjJNT_FREE: "a free joint"}
    for j in joints:
        jname = model.joint(j).name
        kind = kinds.get(int(model.jnt_type[j]))
        if kind is not None:
            raise RobotModelError(f"robot.legs.{leg}.{jname}",
                                  f"joint {jname!r} is {kind}; a leg's joints must be revolute")
        lo, hi = (float(v) for v in model.jnt_range[j])
        if not model.jnt_limited[j] and (lo != 0.0 or hi != 0.0):
            raise RobotModelError(f"robot.legs.{leg}.{jname}",
                                  f"joint {jname!r} has an empty range (lower {lo:g} >= upper "
                                  f"{hi:g}); a leg's joints need lower < upper")
        if not model.jnt_limited[j]:
            raise RobotModelError(f"robot.legs.{leg}.{jname}",
                                  f"joint {jname!r} is continuous (no limits); a leg's joints "
                                  "must be revolute with limits")
    if len(joints) != 3:
        listed = ", ".join(model.joint(j).name for j in joints)
        raise RobotModelError(
            f"robot.legs.{leg}",
            f"the chain {path_names} has {len(joints)} actuated joints ({listed}); "
            "a leg needs exactly 3 revolute joints (coxa, femur, tibia)")


@dataclass(frozen=True)
class _Branch:
    """One subtree hanging from the body, before it is judged a leg."""

    name: str
    bodies: tuple[int, ...]
    joints: tuple[int, ...]
    length: float
    error: RobotModelError | None


def _length(data: mujoco.MjData, path: list[int]) -> float:
    """Distance [m] from the branch's first link frame to its farthest link frame."""
    pts = np.array([data.xpos[b] for b in path])
    return float(np.max(np.linalg.norm(pts - pts[0], axis=1)))


def find_legs(model: mujoco.MjModel, data: mujoco.MjData, root: int, source: str
              ) -> tuple[set[int], list[FoundLeg], list[str]]:
    """The body group, the legs of ``model`` whose robot body is ``root``, and one note per
    branch left out as not a leg (module docstring). ``data`` holds the rest pose."""
    group = body_group(model, root)
    kids = _children(model)
    branches = []
    for parent in sorted(group):
        for start in kids.get(parent, []):
            if start in group:
                continue
            path = _chains(model, start, kids)
            joints = [j for b in path for j in range(model.body_jntadr[b],
                                                      model.body_jntadr[b] + model.body_jntnum[b])]
            names = [model.joint(j).name for j in joints]
            leaf = model.body(path[-1]).name
            name = _affix_name(names) if len(names) > 1 else ""
            name = name or leaf
            chain = " -> ".join([model.body(parent).name] + [model.body(b).name for b in path])
            error = None
            try:
                _check_joints(model, name, joints, chain)
            except RobotModelError as exc:
                error = exc
            branches.append(_Branch(name, tuple(path), tuple(joints), _length(data, path), error))
    good = [b for b in branches if b.error is None]
    typical = float(np.median([b.length for b in good])) if good else 0.0
    notes = []
    for b in branches:
        if b.error is None:
            continue
        if b.length < NOT_A_LEG_SHARE * typical:
            joint_names = ", ".join(model.joint(j).name for j in b.joints) or "no joints"
            notes.append(f"{source}: the branch {b.name!r} ({joint_names}; {b.length:.3f} m "
                         f"against legs of {typical:.3f} m) is not a leg; left out")
        else:
            raise b.error
    legs = [FoundLeg(b.name, b.bodies, (b.joints[0], b.joints[1], b.joints[2])) for b in good]
    if not legs:
        raise RobotModelError(
            "robot.model",
            f"no legs found in {source}: no chain of joints hangs from the body link "
            f"{model.body(root).name!r}")
    names = [leg.name for leg in legs]
    if len(set(names)) != len(names):
        legs = [FoundLeg(model.body(leg.bodies[-1]).name, leg.bodies, leg.joints)
                for leg in legs]
    if len(legs) < 4 or len(legs) % 2:
        raise RobotModelError(
            "robot.model",
            f"{source} has {len(legs)} legs ({', '.join(leg.name for leg in legs)}); "
            "need an even number of legs >= 4")
    return group, legs, notes
