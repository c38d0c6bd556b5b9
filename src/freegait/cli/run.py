"""``freegait run SCENARIO --out DIR``: one episode, its outputs and a summary."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from freegait.cli._common import EXIT_INTERRUPTED, EXIT_OK, error, load
from freegait.errors import ConfigError
from freegait.outputs import check_output_dir


def register(sub: Any) -> None:
    p = sub.add_parser("run", help="run one scenario and write metrics, log and plots")
    p.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--video", action="store_true",
                   help="also record video.mp4 and poster.png (needs sim = \"mujoco\")")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(handler=handle)


def _count(value: Any) -> str:
    return "-" if value is None else str(value)


def format_summary(result: Any, source: str, files: dict[str, Path] | None) -> str:
    """The lines printed after an episode: what ran, how far, how well, where the files are."""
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
        f"  falls {m['falls']}, min stability margin {_margin(m)}, "
        f"workspace violations {m['workspace_violations']}",
        f"  steps {m['steps']}, foothold retries {m['foothold_retries']}, "
        f"deadlock escapes {m['deadlock_escapes']}, duty factor {m['duty_factor']:.2f}",
        f"  catches {_count(m.get('catches'))}, swing aborts {_count(m.get('swing_aborts'))}, "
        f"rightings {m.get('rightings', 0)}, "
        f"longest swing {m.get('longest_swing_s', 0.0):.2f} s",
        f"  stalled: {'yes' if m['stalled'] else 'no'} (longest stall "
        f"{m.get('longest_stall_s', 0.0):.1f} s, {m.get('stall_time_s', 0.0):.1f} s in all; "
        f"net displacement {m.get('displacement_m', 0.0):.3f} m)",
    ]
    if files:
        out = next(iter(files.values())).parent
        lines.append(f"  outputs in {out}/: {', '.join(sorted(files))}")
    return "\n".join(lines)


def _margin(m: dict[str, Any]) -> str:
    """The least static margin, and why it is ``-inf`` when ticks had no foot bearing."""
    text = f"{m['min_stability_margin_m']:.3f} m"
    gaps = m.get("no_support_ticks") or 0
    if gaps and m.get("mean_stability_margin_m") is not None:
        ticks = "tick" if gaps == 1 else "ticks"
        text += (f" ({gaps} {ticks} with no foot bearing, as feet bounce at touch-down; "
                 f"mean {m['mean_stability_margin_m']:.3f} m)")
    return text


def run_and_report(scenario: Any, out: str, *, video: bool, quiet: bool, source: str) -> int:
    """Run ``scenario`` into ``out``, add the report, print the summary unless ``quiet``.

    ``out`` is checked first (a file, an unwritable place or a pseudo file system is refused
    before simulating). Ctrl-C stops the episode and writes what was simulated, with
    ``"interrupted": true`` in metrics.json (exit 130); before the first tick, nothing.
    """
    from freegait.report import REPORT_NAME, write_report
    from freegait.run import run_episode

    check_output_dir(out)
    try:
        result = run_episode(scenario, progress=False if quiet else None, out_dir=out,
                             video=video, interruptible=True)
    except KeyboardInterrupt:
        error("interrupted; no outputs were written")
        return EXIT_INTERRUPTED
    files = dict(result.files or {})
    for extra in ("video.mp4", "poster.png"):
        if video and (Path(out) / extra).is_file():
            files[extra] = Path(out) / extra
    files[REPORT_NAME] = write_report(result, out)
    interrupted = bool(result.metrics.get("interrupted", False))
    if not quiet:
        print(format_summary(result, source, files))
    if interrupted:
        error(f"interrupted; what was simulated is in {out}/")
        return EXIT_INTERRUPTED
    return EXIT_OK


def handle(args: argparse.Namespace) -> int:
    scenario = load(args.scenario)
    if args.video and scenario.sim != "mujoco":
        raise ConfigError("--video", f"needs sim = \"mujoco\" in the scenario, which has sim = "
                                     f"\"{scenario.sim}\"")
    return run_and_report(scenario, args.out, video=args.video, quiet=args.quiet,
                          source=args.scenario)
