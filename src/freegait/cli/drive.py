"""``freegait drive [SCENARIO]``: walk the robot live, steered from the keyboard.

In MuJoCo's viewer on a desktop, or with ``--web`` in a browser page served from this
machine; ``--record DIR`` writes the drive as a scenario that ``freegait run`` replays, with
the usual outputs. See docs/drive.md.
"""

from __future__ import annotations

import argparse
import os
import sys
import tomllib
from pathlib import Path
from typing import Any

from freegait.cli._common import EXIT_OK, load, notice
from freegait.cli.demo import mujoco_available
from freegait.errors import ConfigError

#: The scenario driven when none is given: the hexapod on rough ground.
DEFAULT_SCENARIO = """\
sim = "kinematic"
[terrain]
kind = "rough"
amplitude = 0.02
wavelength = 0.4
[mujoco]
region = [-4.0, 4.0, -4.0, 4.0]
[[commands]]
t = 0.0
stop = true
"""


def register(sub: Any) -> None:
    p = sub.add_parser("drive", help="walk the robot live, steered from the keyboard")
    p.add_argument("scenario", metavar="SCENARIO", nargs="?", default=None,
                   help="scenario TOML file: robot, terrain, controller, initial stance "
                        "(default: the hexapod on rough ground)")
    p.add_argument("--sim", choices=("kinematic", "mujoco"), default=None,
                   help="simulator (default: mujoco when installed, else the scenario's)")
    p.add_argument("--web", action="store_true",
                   help="serve the live view to a browser instead of opening MuJoCo's viewer")
    p.add_argument("--host", default="127.0.0.1",
                   help="address the web view binds (default 127.0.0.1: this machine only)")
    p.add_argument("--port", type=int, default=8765, metavar="N",
                   help="port of the web view (default 8765; 0: any free port)")
    p.add_argument("--record", default=None, metavar="DIR",
                   help="when the drive ends, write it as scenario.toml with the usual outputs")
    p.add_argument("--rate", type=float, default=1.0, metavar="R",
                   help="simulated seconds per wall second (default 1: real time)")
    p.set_defaults(handler=handle)


def drive_scenario(path: str | None, sim: str | None) -> Any:
    """The scenario to drive, on ``sim`` (None: MuJoCo when installed, else as written)."""
    from freegait.scenario import load_scenario, scenario_from_dict

    scenario = load(path) if path is not None else load_scenario(DEFAULT_SCENARIO)
    if sim is None and mujoco_available():
        sim = "mujoco"
    if sim is None or sim == scenario.sim:
        return scenario
    import tomlkit

    doc = tomlkit.parse(scenario.source)
    doc["sim"] = sim
    text = tomlkit.dumps(doc)
    return scenario_from_dict(tomllib.loads(text), source=text, source_path=scenario.source_path)


def _check_record_dir(path: str) -> None:
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ConfigError("--record", f"{path} exists and is not a directory")
    parent = out if out.exists() else next((p for p in out.absolute().parents if p.exists()),
                                           Path("/"))
    if not os.access(parent, os.W_OK | os.X_OK) or str(out.absolute()).startswith("/proc"):
        raise ConfigError("--record", f"cannot write into {path}")


def handle(args: argparse.Namespace) -> int:
    from freegait.live.loop import LiveLoop
    from freegait.live.pacing import Pacer
    from freegait.live.session import LiveSession

    if args.record is not None:
        _check_record_dir(args.record)
    if not 0 <= args.port <= 65535:
        raise ConfigError("--port", f"must be in 0..65535, got {args.port}")
    if not (args.rate > 0 and args.rate < float("inf")):
        raise ConfigError("--rate", f"must be a finite number > 0, got {args.rate}")
    if not args.web and not os.environ.get("DISPLAY"):
        raise ConfigError("drive", "MuJoCo's viewer needs a display (DISPLAY is not set); "
                                   "use --web to drive from a browser")
    if not args.web and not mujoco_available():
        raise ConfigError("drive", "the desktop viewer needs MuJoCo "
                                   "(pip install 'freegait[mujoco]'); or use --web")
    scenario = drive_scenario(args.scenario, args.sim)
    loop = LiveLoop(LiveSession(scenario), Pacer(rate=args.rate))
    source = args.scenario or "built-in drive scenario"
    notice(f"driving {source} on the {scenario.sim} simulator; see docs/drive.md for the keys")
    try:
        if args.web:
            from freegait.live.web import run_web

            def ready(port: int) -> None:
                host = args.host if ":" not in args.host else f"[{args.host}]"
                notice(f"web view at http://{host}:{port}/ (Ctrl-C to stop)")

            run_web(loop, args.host, args.port, ready)
        else:
            from freegait.live.desktop import run_desktop

            run_desktop(loop)
    except KeyboardInterrupt:
        pass
    except OSError as exc:
        raise ConfigError("--port", f"cannot serve on {args.host}:{args.port}: {exc}") from None
    if args.record is not None:
        _write(loop, args.record)
    return EXIT_OK


def _write(loop: Any, out: str) -> None:
    from freegait.cli.run import format_summary
    from freegait.live.recording import write_recording

    with loop.lock:
        files = write_recording(loop.session, out)
        result = loop.session.result()
    print(format_summary(result, "drive", files), file=sys.stdout)
