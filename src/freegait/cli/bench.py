"""``freegait bench``: time the controller, the simulators and the sweep machinery."""

from __future__ import annotations

import argparse
from typing import Any


def register(sub: Any) -> None:
    p = sub.add_parser("bench", help="time the controller and the simulators")
    p.add_argument("--json", default=None, metavar="PATH", help="also write the figures as JSON")
    p.add_argument("--quick", action="store_true", help="short episodes (noisier figures)")
    p.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from freegait.bench import bench_command
    from freegait.sweep.benchmark import register_sweep_benchmark

    register_sweep_benchmark()
    code: int = bench_command(args.json, args.quick)
    return code
