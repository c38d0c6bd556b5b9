"""``freegait check FILE``: validate a scenario file without running it."""

from __future__ import annotations

import argparse
from typing import Any

from freegait.cli._common import EXIT_OK, load


def register(sub: Any) -> None:
    p = sub.add_parser("check", help="validate a scenario file without running it")
    p.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    p.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    scenario = load(args.scenario)
    robot = scenario.build_robot()
    print(f"freegait: {args.scenario}: ok ({robot.name}, {robot.n_legs} legs; "
          f"{scenario.terrain_kind} terrain; {len(scenario.schedule.commands)} commands; "
          f"{scenario.duration:g} s on the {scenario.sim} simulator)")
    return EXIT_OK
