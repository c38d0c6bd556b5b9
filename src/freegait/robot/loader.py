"""Robots described in TOML files, and resolving a scenario's ``robot.model``.

A robot file has the same fields as :class:`~freegait.robot.model.RobotModel` (SI units)::

    name = "hexapod"
    [body]                      # all optional: length, width, height [m], mass [kg]
    length = 0.30
    width = 0.16
    [leg_defaults]              # optional: shared by every leg unless the leg overrides it
    coxa = 0.05                 # link lengths [m]
    femur = 0.10
    tibia = 0.14
    reach = 0.15                # horizontal mount-to-reference distance [m]
    standing_height = 0.10      # body centre over the reference feet [m]
    workspace_radius = 0.06     # workspace cylinder [m]
    [[legs]]                    # in ring order around the body
    name = "L1"
    mount = [0.12, 0.08, 0.0]   # coxa joint in the body frame [m]
    yaw_deg = 45.0              # rest direction (or yaw [rad])

Every leg key of ``[leg_defaults]`` may also be set per leg, and a leg may give its
``reference = [x, y, z]`` explicitly instead of deriving it from ``reach`` and
``standing_height``. Unknown keys and impossible robots are refused with an error naming the
field and the leg.
"""

from __future__ import annotations

import functools
import math
import sys
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from freegait import validation
from freegait.errors import RobotModelError
from freegait.robot.builtin import BUILTIN_ROBOTS, builtin_robot
from freegait.robot.description import MJCF_SUFFIXES, URDF_SUFFIXES
from freegait.robot.imported import load_description
from freegait.robot.leg import LegGeometry
from freegait.robot.model import LegSpec, RobotModel
from freegait.robot.ring import reorder_note, ring_order

#: Defaults of ``[leg_defaults]``: those of the built-in robots (:func:`ring_robot`) and of
#: :class:`LegGeometry` for limits and masses.
LEG_DEFAULTS: dict[str, Any] = {
    "coxa": 0.05,
    "femur": 0.10,
    "tibia": 0.14,
    "q_min": (-1.1, -1.4, 0.0),
    "q_max": (1.1, 1.4, 2.8),
    "coxa_mass": 0.03,
    "femur_mass": 0.06,
    "tibia_mass": 0.04,
    "reach": 0.15,
    "standing_height": 0.10,
    "workspace_radius": 0.06,
    "workspace_below": 0.05,
    "workspace_above": 0.05,
}

#: Defaults of ``[body]``: those of :class:`RobotModel`.
BODY_DEFAULTS: dict[str, float] = {"length": 0.30, "width": 0.16, "height": 0.05, "mass": 1.5}

_TOP_KEYS = ("name", "body", "leg_defaults", "legs")
_LEG_KEYS = ("name", "mount", "yaw", "yaw_deg", "reference", *LEG_DEFAULTS)
_PREFIX = "robot"


def _err(field: str, message: str) -> RobotModelError:
    return RobotModelError(f"{_PREFIX}.{field}" if field else _PREFIX, message)


def _triple(fields: validation.Fields, name: str) -> tuple[float, float, float]:
    a, b, c = fields.vector(name, 3)
    return (a, b, c)


def _leg_value(fields: validation.Fields, name: str) -> Any:
    """One leg parameter of a leg or of ``[leg_defaults]``: joint limits [rad], masses [kg]
    and ``reach`` [m] >= 0, lengths [m] > 0."""
    if name in ("q_min", "q_max"):
        return _triple(fields, name)
    if name.endswith("_mass") or name == "reach":
        return fields.real(name, lo=0.0)
    return fields.real(name, lo=0.0, lo_open=True)


def robot_from_dict(data: Mapping[str, Any], default_name: str = "robot") -> RobotModel:
    """Build a :class:`RobotModel` from the parsed contents of a robot TOML file."""
    top = validation.Fields(data, _PREFIX, _TOP_KEYS, error=RobotModelError)
    name = top.text("name", default_name)
    body_table = top.table("body", BODY_DEFAULTS)
    body = dict(BODY_DEFAULTS)
    for key in body_table.data:
        body[key] = body_table.real(key, lo=0.0, lo_open=True)
    default_table = top.table("leg_defaults", LEG_DEFAULTS)
    defaults = dict(LEG_DEFAULTS)
    for key in default_table.data:
        defaults[key] = _leg_value(default_table, key)

    legs_raw = data.get("legs")
    if not isinstance(legs_raw, list) or not legs_raw:
        raise _err("legs", "need an [[legs]] table per leg, in ring order around the body")
    specs = [_leg_spec(i, leg, defaults) for i, leg in enumerate(legs_raw)]
    leg_index = {spec.geometry.name: i for i, spec in enumerate(specs)}
    try:
        specs = _in_ring_order(specs, f"robot {name}")
        return RobotModel(
            name=name,
            legs=tuple(specs),
            body_length=body["length"],
            body_width=body["width"],
            body_height=body["height"],
            body_mass=body["mass"],
        )
    except RobotModelError as exc:
        raise _renamed(exc, leg_index) from None


def _in_ring_order(specs: list[LegSpec], source: str) -> list[LegSpec]:
    """The legs around the body by their mounts (:mod:`freegait.robot.ring`), saying so on
    stderr if the file listed them otherwise."""
    if len(specs) < 3:
        return specs  # too few for a ring; the model refuses them
    names = [spec.geometry.name for spec in specs]
    order = ring_order(names, np.array([spec.geometry.mount_in_body for spec in specs]))
    note = reorder_note(source, names, order)
    if note:
        print(f"freegait: {note}", file=sys.stderr)
    return [specs[i] for i in order]


def _renamed(exc: RobotModelError, leg_index: Mapping[str, int]) -> RobotModelError:
    """Turn the model's ``legs.<name>.<attr>`` into ``robot.legs[i].<attr>`` naming the leg."""
    parts = exc.field.split(".", 2)
    if len(parts) >= 2 and parts[0] == "legs" and parts[1] in leg_index:
        rest = f".{parts[2]}" if len(parts) == 3 else ""
        return _err(f"legs[{leg_index[parts[1]]}]{rest}", f"leg {parts[1]}: {exc.message}")
    return _err(exc.field, exc.message)


def _leg_spec(i: int, raw: Any, defaults: Mapping[str, Any]) -> LegSpec:
    leg = validation.Fields(raw, f"{_PREFIX}.legs[{i}]", _LEG_KEYS, error=RobotModelError)
    name = leg.text("name")
    if "mount" not in leg:
        raise _err(f"legs[{i}].mount", f"leg {name}: missing; give [x, y, z] in m")
    mount = _triple(leg, "mount")
    if ("yaw" in leg) == ("yaw_deg" in leg):
        raise _err(f"legs[{i}].yaw", f"leg {name}: give exactly one of yaw [rad] or yaw_deg [deg]")
    yaw = leg.real("yaw") if "yaw" in leg else math.radians(leg.real("yaw_deg"))
    p = dict(defaults)
    for key in LEG_DEFAULTS:
        if key in leg:
            p[key] = _leg_value(leg, key)
    if "reference" in leg:
        reference = _triple(leg, "reference")
    else:
        reference = (
            mount[0] + p["reach"] * math.cos(yaw),
            mount[1] + p["reach"] * math.sin(yaw),
            -p["standing_height"],
        )
    try:
        geometry = LegGeometry(
            name=name,
            mount_in_body=mount,
            mount_yaw=yaw,
            coxa=p["coxa"],
            femur=p["femur"],
            tibia=p["tibia"],
            q_min=p["q_min"],
            q_max=p["q_max"],
            coxa_mass=p["coxa_mass"],
            femur_mass=p["femur_mass"],
            tibia_mass=p["tibia_mass"],
        )
        return LegSpec(
            geometry,
            reference,
            p["workspace_radius"],
            p["workspace_below"],
            p["workspace_above"],
        )
    except RobotModelError as exc:
        raise _renamed(exc, {name: i}) from None


def load_robot(path: str | Path) -> RobotModel:
    """Load a robot from a TOML file (format in the module docstring and the README), or
    from a URDF or MJCF description (:func:`freegait.robot.imported.load_description`)."""
    p = Path(path)
    if p.suffix.lower() in URDF_SUFFIXES + MJCF_SUFFIXES:
        return load_description(p)
    _, data = validation.read_toml(p, f"{_PREFIX}.model", file_kind="robot file",
                                   error=RobotModelError)
    return robot_from_dict(data, default_name=p.stem)


def resolve_robot(model: str, base_dir: str | Path | None = None,
                  overrides: Mapping[str, float] | None = None) -> RobotModel:
    """A built-in robot by name, or a robot file by path: TOML, URDF or MJCF.

    Args:
        model: a name in :data:`BUILTIN_ROBOTS`, or a path (anything ending in ``.toml``,
            ``.urdf`` or ``.xml``, or containing a path separator).
        base_dir: directory that relative paths are relative to (the scenario file's).
        overrides: stance values fixed by the scenario (``standing_height``,
            ``workspace_radius``, ...; :mod:`freegait.robot.stance`), for URDF and MJCF
            robots, whose stance is otherwise chosen automatically.
    """
    if not isinstance(model, str) or not model:
        raise _err("model", f"must be a built-in name ({', '.join(BUILTIN_ROBOTS)}) or a path")
    described = model.lower().endswith((*URDF_SUFFIXES, *MJCF_SUFFIXES, ".xacro"))
    if overrides and not described:
        key = next(iter(overrides))
        raise _err(key, "only for robots described in URDF or MJCF (their stance is chosen "
                   "automatically); a TOML robot states its stance in its file")
    if model in BUILTIN_ROBOTS:
        return _builtin_cached(model)
    if described or model.endswith(".toml") or "/" in model or "\\" in model:
        path = Path(model).expanduser()
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
        try:
            stat = path.resolve().stat()
        except OSError:
            return load_robot(path)  # raises the clear error about the missing file
        fixed = tuple(sorted((overrides or {}).items()))
        if described:
            return _description_cached(str(path.resolve()), stat.st_mtime_ns, stat.st_size,
                                       fixed)
        return _file_cached(str(path.resolve()), stat.st_mtime_ns, stat.st_size)
    return builtin_robot(model)  # raises the ConfigError listing the built-ins


# Robot models are immutable and checking one (every leg against its whole workspace) costs
# more than a short episode, so each is built once per process; a file is read again when
# it changes.
@functools.cache
def _builtin_cached(name: str) -> RobotModel:
    return builtin_robot(name)


@functools.lru_cache(maxsize=16)
def _description_cached(path: str, mtime_ns: int, size: int,
                        overrides: tuple[tuple[str, float], ...]) -> RobotModel:
    return load_description(Path(path), dict(overrides))


@functools.lru_cache(maxsize=64)
def _file_cached(path: str, mtime_ns: int, size: int) -> RobotModel:
    return load_robot(Path(path))
