"""The ``freegait`` command: run scenarios and the demo, list robots, check files.

Exit codes: 0 success; 1 a failure while simulating; 2 bad input (a malformed scenario or
robot file, an unknown field, a missing file, a usage error), reported as one line
``freegait: error: <field>: <message>`` with nothing written to the output directory.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from freegait.errors import ConfigError, FreegaitError

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2


class _BadInputError(Exception):
    """Any freegait error while loading input: always exit code 2."""


def _load(path: str) -> Any:
    from freegait.scenario import load_scenario

    try:
        return load_scenario(Path(path))
    except FreegaitError as exc:
        raise _BadInputError(str(exc)) from exc


def _error(message: object) -> None:
    text = " ".join(str(message).split())  # always one line
    print(f"freegait: error: {text}", file=sys.stderr)


def _notice(message: str) -> None:
    print(f"freegait: {message}", file=sys.stderr)


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="freegait",
        description="Free-gait control of multi-legged robots (Porta & Celaya): "
        "run scenarios, the demo, and check scenario files.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    run = sub.add_parser("run", help="run one scenario and write metrics, log and plots")
    run.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    run.add_argument("--out", required=True, metavar="DIR", help="output directory")
    run.add_argument("--video", action="store_true",
                     help="also record video.mp4 and poster.png (needs sim = \"mujoco\")")
    run.add_argument("--quiet", action="store_true", help="no progress bar and no summary")

    demo = sub.add_parser("demo", help="run the built-in demo scenario")
    demo.add_argument("--out", default="out/demo", metavar="DIR",
                      help="output directory (default: out/demo)")
    demo.add_argument("--kinematic", action="store_true",
                      help="use the kinematic simulator (no MuJoCo, no video)")
    demo.add_argument("--quiet", action="store_true", help="no progress bar and no summary")

    sub.add_parser("robots", help="list the built-in robots")

    bench = sub.add_parser("bench", help="time the controller and the simulators")
    bench.add_argument("--json", default=None, metavar="PATH",
                       help="also write the figures as JSON")
    bench.add_argument("--quick", action="store_true", help="short episodes (noisier figures)")

    results = sub.add_parser("results", help="regenerate docs/results.md (long: sweeps)")
    results.add_argument("--out", default="docs/results.md", metavar="PATH",
                         help="the page to write (default: docs/results.md)")
    results.add_argument("--work", default="out/results", metavar="DIR",
                         help="where the sweeps keep their episodes (resumable)")
    results.add_argument("--seeds", type=int, default=30, metavar="N",
                         help="terrains per cell of the gait comparison (default 30)")
    results.add_argument("--workers", type=int, default=None, metavar="N",
                         help="parallel episodes (default: all cores)")
    results.add_argument("--no-mujoco", action="store_true", help="skip the MuJoCo episodes")
    results.add_argument("--quiet", action="store_true", help="no progress bars")

    check = sub.add_parser("check", help="validate a scenario file without running it")
    check.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")

    sweep = sub.add_parser("sweep", help="run a parameter sweep (docs/sweeps.md); resumable")
    sweep.add_argument("sweep", metavar="SWEEP", help="sweep TOML file")
    sweep.add_argument("--out", required=True, metavar="DIR", help="sweep directory")
    sweep.add_argument("--workers", type=int, default=None, metavar="N",
                       help="parallel episodes (default: the number of CPUs; 1: in-process)")
    sweep.add_argument("--engine", default="local", choices=("local", "ray"),
                       help="local processes (default) or Ray tasks")
    sweep.add_argument("--address", default=None, metavar="ADDR",
                       help="Ray cluster address (--engine ray; default: a local Ray instance)")
    sweep.add_argument("--force", action="store_true",
                       help="reuse a directory of another sweep (keeps its matching episodes)")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    return parser


def _count(value: Any) -> str:
    return "-" if value is None else str(value)


def _format_summary(result: Any, source: str, files: dict[str, Path] | None) -> str:
    m, scenario = result.metrics, result.scenario
    fraction = m.get("speed_fraction")
    frac = f" ({fraction:.2f} of the tripod speed)" if fraction is not None else ""
    robot = result.log.meta.get("robot", "?")
    terrain = scenario.terrain_kind if scenario is not None else "?"
    lines = [
        f"freegait: {source}: {m['sim_time_s']:.1f} s simulated in {m['wall_time_s']:.1f} s "
        f"({scenario.sim if scenario else '?'} simulator, {robot} on {terrain} terrain)",
        f"  distance {m['distance_m']:.3f} m, mean speed {m['mean_speed_mps']:.3f} m/s{frac}, "
        f"yaw change {m['yaw_change_rad']:.2f} rad",
        f"  tracking error max {1000 * m['tracking_error_max_m']:.1f} mm, "
        f"heading error max {m['heading_error_max_rad']:.3f} rad",
        f"  falls {m['falls']}, min stability margin {m['min_stability_margin_m']:.3f} m, "
        f"workspace violations {m['workspace_violations']}",
        f"  steps {m['steps']}, foothold retries {m['foothold_retries']}, "
        f"deadlock escapes {m['deadlock_escapes']}, duty factor {m['duty_factor']:.2f}",
        f"  catches {_count(m.get('catches'))}, swing aborts {_count(m.get('swing_aborts'))}, "
        f"longest swing {m.get('longest_swing_s', 0.0):.2f} s",
        f"  stalled: {'yes' if m['stalled'] else 'no'} (longest stall "
        f"{m.get('longest_stall_s', 0.0):.1f} s, {m.get('stall_time_s', 0.0):.1f} s in all; "
        f"net displacement {m.get('displacement_m', 0.0):.3f} m)",
    ]
    if files:
        out = next(iter(files.values())).parent
        lines.append(f"  outputs in {out}/: {', '.join(sorted(files))}")
    return "\n".join(lines)


def _run(scenario: Any, out: str, *, video: bool, quiet: bool, source: str) -> int:
    from freegait.run import run_episode

    result = run_episode(scenario, progress=False if quiet else None, out_dir=out, video=video)
    files = dict(result.files or {})
    for extra in ("video.mp4", "poster.png"):
        if video and (Path(out) / extra).is_file():
            files[extra] = Path(out) / extra
    from freegait.report import REPORT_NAME, write_report

    files[REPORT_NAME] = write_report(result, out)
    if not quiet:
        print(_format_summary(result, source, files))
    return EXIT_OK


def _mujoco_available() -> bool:
    return importlib.util.find_spec("mujoco") is not None


def _cmd_run(args: argparse.Namespace) -> int:
    scenario = _load(args.scenario)
    if args.video and scenario.sim != "mujoco":
        raise ConfigError("--video", f"needs sim = \"mujoco\" in the scenario, which has sim = "
                                     f"\"{scenario.sim}\"")
    return _run(scenario, args.out, video=args.video, quiet=args.quiet, source=args.scenario)


def _cmd_demo(args: argparse.Namespace) -> int:
    from freegait import scenario as scenarios

    text = scenarios.demo_scenario_text()
    video = False
    if not args.kinematic:
        if _mujoco_available():
            # Edit the text, not the dataclass, so the scenario.toml written is what ran.
            text = text.replace('sim = "kinematic"', 'sim = "mujoco"', 1)
            video = True
        else:
            _notice("MuJoCo is not installed (pip install 'freegait[mujoco]'); "
                    "running the demo on the kinematic simulator, without video")
    scenario = scenarios.load_scenario(text)
    return _run(scenario, args.out, video=video and scenario.sim == "mujoco", quiet=args.quiet,
                source="demo")


def _cmd_robots(_: argparse.Namespace) -> int:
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


def _cmd_check(args: argparse.Namespace) -> int:
    scenario = _load(args.scenario)
    robot = scenario.build_robot()
    print(f"freegait: {args.scenario}: ok ({robot.name}, {robot.n_legs} legs; "
          f"{scenario.terrain_kind} terrain; {len(scenario.schedule.commands)} commands; "
          f"{scenario.duration:g} s on the {scenario.sim} simulator)")
    return EXIT_OK


def _cmd_sweep(args: argparse.Namespace) -> int:
    from freegait.sweep import sweep_command

    return sweep_command(args)


def _cmd_bench(args: argparse.Namespace) -> int:
    import freegait.sweep.benchmark  # noqa: F401  (registers the sweep benchmark)
    from freegait.bench import bench_command

    return bench_command(args.json, args.quick)


def _cmd_results(args: argparse.Namespace) -> int:
    import freegait.sweep.benchmark  # noqa: F401  (registers the sweep benchmark)
    from freegait.results import ResultsConfig, write_results

    cfg = ResultsConfig(seeds=args.seeds, workers=args.workers, mujoco=not args.no_mujoco)
    path = write_results(args.out, args.work, cfg, progress=not args.quiet)
    print(f"freegait: results written to {path}")
    return EXIT_OK


_COMMANDS = {
    "run": _cmd_run,
    "demo": _cmd_demo,
    "robots": _cmd_robots,
    "check": _cmd_check,
    "sweep": _cmd_sweep,
    "bench": _cmd_bench,
    "results": _cmd_results,
}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``freegait`` command; returns the exit code."""
    if not os.environ.get("DISPLAY"):
        # Offscreen MuJoCo rendering needs EGL without a display; set before mujoco loads.
        os.environ.setdefault("MUJOCO_GL", "egl")
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: usage errors exit 2, --help exits 0
        return int(exc.code) if isinstance(exc.code, int) else EXIT_BAD_INPUT
    try:
        return _COMMANDS[args.command](args)
    except (_BadInputError, ConfigError) as exc:
        _error(exc)
        return EXIT_BAD_INPUT
    except FreegaitError as exc:
        _error(exc)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        _error("interrupted; no outputs were written")
        return 130
    except BrokenPipeError:
        return EXIT_FAILURE


if __name__ == "__main__":
    sys.exit(main())
