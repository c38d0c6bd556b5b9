"""``freegait check FILE``: validate a scenario, robot or sweep file without running it.

The kind is told from the file: a URDF or MJCF (``.urdf``, ``.xml``) is a robot; a TOML file
with ``legs`` or ``body`` is a robot, one with ``axes`` or ``base`` a sweep, any other a
scenario.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from freegait import validation as v
from freegait.cli._common import EXIT_OK, load
from freegait.errors import ConfigError

#: Top-level keys that make a TOML file a robot, or a sweep.
ROBOT_KEYS = ("legs", "body", "leg_defaults")
SWEEP_KEYS = ("axes", "base")
#: Suffixes of robot descriptions in other formats.
ROBOT_SUFFIXES = (".urdf", ".xml", ".mjcf")


def register(sub: Any) -> None:
    p = sub.add_parser("check", help="validate a scenario, robot or sweep file without running it")
    p.add_argument("file", metavar="FILE", help="scenario, robot or sweep TOML file")
    p.set_defaults(handler=handle)


def file_kind(path: Path) -> str:
    """``"robot"``, ``"sweep"`` or ``"scenario"`` (bad TOML is left to the loaders)."""
    if path.suffix.lower() in ROBOT_SUFFIXES:
        return "robot"
    try:
        data = v.read_toml(path, "file")[1]
    except ConfigError:
        return "scenario"  # the scenario loader reports the problem
    if any(k in data for k in ROBOT_KEYS):
        return "robot"
    if any(k in data for k in SWEEP_KEYS):
        return "sweep"
    return "scenario"


def _check_robot(path: Path) -> str:
    from freegait.robot.loader import resolve_robot

    robot = resolve_robot(str(path.resolve()))
    return (f"robot {robot.name}, {robot.n_legs} legs ({' '.join(robot.leg_names)}), "
            f"{robot.total_mass:.2f} kg, standing height {robot.standing_height:.3f} m")


def _check_sweep(path: Path) -> str:
    from freegait.sweep import load_sweep
    from freegait.sweep.grid import check_axes

    spec = load_sweep(path)
    check_axes(spec)
    axes = ", ".join(f"{a.name} ({len(a.values)})" for a in spec.axes)
    return f"sweep {spec.name}, {spec.n_episodes} episodes over {axes}"


def _check_scenario(path: Path) -> str:
    scenario = load(str(path))
    robot = scenario.build_robot()
    return (f"{robot.name}, {robot.n_legs} legs; {scenario.terrain_kind} terrain; "
            f"{len(scenario.schedule.commands)} commands; {scenario.duration:g} s on the "
            f"{scenario.sim} simulator")


def handle(args: argparse.Namespace) -> int:
    path = Path(args.file)
    checks = {"robot": _check_robot, "sweep": _check_sweep, "scenario": _check_scenario}
    print(f"freegait: {args.file}: ok ({checks[file_kind(path)](path)})")
    return EXIT_OK
