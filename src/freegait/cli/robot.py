"""``freegait robot inspect|export``: look at a robot description, write a robot as URDF."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from freegait.cli._common import EXIT_OK, BadInputError
from freegait.errors import FreegaitError


def register(sub: Any) -> None:
    p = sub.add_parser("robot", help="inspect a robot (URDF, MJCF, TOML or built-in) or "
                       "export a built-in robot as URDF")
    actions = p.add_subparsers(dest="action", required=True, metavar="ACTION")
    inspect = actions.add_parser("inspect", help="legs, masses, chosen stance and a top view")
    inspect.add_argument("file", metavar="FILE", help="robot file (.urdf, .xml, .toml) or name")
    inspect.add_argument("--png", metavar="PATH",
                         help="top-view picture (default: <robot name>-top.png)")
    inspect.set_defaults(handler=handle_inspect)
    export = actions.add_parser("export", help="write a built-in robot as URDF")
    export.add_argument("name", metavar="NAME", help="built-in robot name or robot TOML file")
    export.add_argument("--urdf", required=True, metavar="OUT", help="URDF file to write")
    export.set_defaults(handler=handle_export)


def _robot(model: str) -> Any:
    from freegait.robot.loader import resolve_robot

    try:
        return resolve_robot(model, Path.cwd())
    except FreegaitError as exc:
        raise BadInputError(str(exc)) from exc


def handle_inspect(args: argparse.Namespace) -> int:
    from freegait.robot.inspect import draw_top_view, inspect_text

    robot = _robot(args.file)
    png = Path(args.png) if args.png else Path(f"{robot.name}-top.png")
    if not png.parent.is_dir():
        raise BadInputError(f"--png: no such directory: {png.parent}")
    print(inspect_text(robot), end="")
    draw_top_view(robot, png)
    print(f"top view: {png}")
    return EXIT_OK


def handle_export(args: argparse.Namespace) -> int:
    from freegait.robot.leg import LegGeometry
    from freegait.robot.urdf_export import write_urdf

    robot = _robot(args.name)
    if not all(isinstance(leg.geometry, LegGeometry) for leg in robot.legs):
        raise BadInputError(f"robot.model: {args.name} is already a description; export "
                            "writes built-in and TOML robots")
    out = Path(args.urdf)
    if not out.parent.is_dir():
        raise BadInputError(f"--urdf: no such directory: {out.parent}")
    write_urdf(robot, out)
    print(f"freegait: {robot.name} written to {out}")
    return EXIT_OK
