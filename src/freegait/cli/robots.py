"""``freegait robots``: the built-in robots."""

from __future__ import annotations

import argparse
from typing import Any

from freegait.cli._common import EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser("robots", help="list the built-in robots")
    p.set_defaults(handler=handle)


def handle(_: argparse.Namespace) -> int:
    from freegait.robot import BUILTIN_ROBOTS

    # length: RMS distance of the reference feet from the body centre.
    print(f"{'name':<10} {'legs':>4} {'mass [kg]':>9} {'height [m]':>10} {'length [m]':>10}  "
          "leg names (ring order)")
    for name, build in BUILTIN_ROBOTS.items():
        robot = build()
        print(f"{name:<10} {robot.n_legs:>4} {robot.total_mass:>9.2f} "
              f"{robot.standing_height:>10.3f} {robot.characteristic_length:>10.3f}  "
              f"{' '.join(robot.leg_names)}")
    return EXIT_OK
