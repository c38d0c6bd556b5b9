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
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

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


def _check_keys(table: Mapping[str, Any], allowed: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in allowed:
            field = f"{where}.{key}" if where else key
            raise _err(field, f"unknown field; allowed: {', '.join(allowed)}")


def _number(value: Any, field: str, *, positive: bool = False, non_negative: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _err(field, f"must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise _err(field, f"must be > 0, got {value!r}")
    if non_negative and value < 0:
        raise _err(field, f"must be >= 0, got {value!r}")
    return float(value)


def _triple(value: Any, field: str) -> tuple[float, float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise _err(field, f"must be a list of 3 numbers, got {value!r}")
    a, b, c = (_number(v, f"{field}[{k}]") for k, v in enumerate(value))
    return (a, b, c)


def _table(value: Any, field: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise _err(field, f"must be a table, got {value!r}")
    return value


def _leg_value(name: str, value: Any, field: str) -> Any:
    if name in ("q_min", "q_max"):
        return _triple(value, field)
    if name.endswith("_mass") or name == "reach":
        return _number(value, field, non_negative=True)
    return _number(value, field, positive=True)


def robot_from_dict(data: Mapping[str, Any], default_name: str = "robot") -> RobotModel:
    """Build a :class:`RobotModel` from the parsed contents of a robot TOML file."""
    _check_keys(data, _TOP_KEYS, "")
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name:
        raise _err("name", f"must be a non-empty string, got {name!r}")

    body = dict(BODY_DEFAULTS)
    body_table = _table(data.get("body", {}), "body")
    _check_keys(body_table, tuple(BODY_DEFAULTS), "body")
    for key, value in body_table.items():
        body[key] = _number(value, f"body.{key}", positive=True)

    defaults = dict(LEG_DEFAULTS)
    default_table = _table(data.get("leg_defaults", {}), "leg_defaults")
    _check_keys(default_table, tuple(LEG_DEFAULTS), "leg_defaults")
    for key, value in default_table.items():
        defaults[key] = _leg_value(key, value, f"leg_defaults.{key}")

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
    where = f"legs[{i}]"
    leg = _table(raw, where)
    _check_keys(leg, _LEG_KEYS, where)
    name = leg.get("name")
    if not isinstance(name, str) or not name:
        raise _err(f"{where}.name", f"must be a non-empty string, got {name!r}")
    if "mount" not in leg:
        raise _err(f"{where}.mount", f"leg {name}: missing; give [x, y, z] in m")
    mount = _triple(leg["mount"], f"{where}.mount")
    if ("yaw" in leg) == ("yaw_deg" in leg):
        raise _err(f"{where}.yaw", f"leg {name}: give exactly one of yaw [rad] or yaw_deg [deg]")
    if "yaw" in leg:
        yaw = _number(leg["yaw"], f"{where}.yaw")
    else:
        yaw = math.radians(_number(leg["yaw_deg"], f"{where}.yaw_deg"))
    p = dict(defaults)
    for key in LEG_DEFAULTS:
        if key in leg:
            p[key] = _leg_value(key, leg[key], f"{where}.{key}")
    if "reference" in leg:
        reference = _triple(leg["reference"], f"{where}.reference")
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
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise _err("model", f"no such robot file: {p}") from None
    except OSError as exc:
        raise _err("model", f"cannot read robot file {p}: {exc.strerror}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _err("model", f"invalid TOML in {p}: {exc}") from None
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
    described = model.lower().endswith(URDF_SUFFIXES + MJCF_SUFFIXES)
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
