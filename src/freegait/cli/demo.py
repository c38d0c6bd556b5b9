"""``freegait demo``: the built-in demo scenario (MuJoCo with video when installed)."""

from __future__ import annotations

import argparse
import importlib.util
from typing import Any

from freegait.cli._common import notice
from freegait.cli.run import run_and_report


def register(sub: Any) -> None:
    p = sub.add_parser("demo", help="run the built-in demo scenario")
    p.add_argument("--out", default="out/demo", metavar="DIR",
                   help="output directory (default: out/demo)")
    p.add_argument("--kinematic", action="store_true",
                   help="use the kinematic simulator (no MuJoCo, no video)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(handler=handle)


def mujoco_available() -> bool:
    return importlib.util.find_spec("mujoco") is not None


def handle(args: argparse.Namespace) -> int:
    from freegait import scenario as scenarios

    text = scenarios.demo_scenario_text()
    video = False
    if not args.kinematic:
        if mujoco_available():
            # Edit the text, not the dataclass, so the scenario.toml written is what ran.
            text = text.replace('sim = "kinematic"', 'sim = "mujoco"', 1)
            video = True
        else:
            notice("MuJoCo is not installed (pip install 'freegait[mujoco]'); "
                   "running the demo on the kinematic simulator, without video")
    scenario = scenarios.load_scenario(text)
    return run_and_report(scenario, args.out, video=video and scenario.sim == "mujoco",
                          quiet=args.quiet, source="demo")
