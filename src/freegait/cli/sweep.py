"""``freegait sweep SWEEP --out DIR``: a parameter sweep (docs/sweeps.md); resumable."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from freegait.cli._common import EXIT_FAILURE, EXIT_INTERRUPTED, EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser("sweep", help="run a parameter sweep (docs/sweeps.md); resumable")
    p.add_argument("sweep", metavar="SWEEP", help="sweep TOML file")
    p.add_argument("--out", required=True, metavar="DIR", help="sweep directory")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="parallel episodes (default: the number of CPUs; 1: in-process)")
    p.add_argument("--engine", default="local", choices=("local", "ray"),
                   help="local processes (default) or Ray tasks")
    p.add_argument("--address", default=None, metavar="ADDR",
                   help="Ray cluster address (--engine ray; default: a local Ray instance)")
    p.add_argument("--force", action="store_true",
                   help="reuse a directory of another sweep (keeps its matching episodes)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    p.set_defaults(handler=handle)


def format_outcome(outcome: Any, spec: Any) -> str:
    """The summary printed after a sweep."""
    s = outcome.summary
    done_before = outcome.total - outcome.ran
    lines = [
        f"freegait: sweep {spec.name}: {outcome.total} episodes ({outcome.ran} run now"
        + (f", {done_before} already done" if done_before else "")
        + f") in {outcome.elapsed_s:.1f} s, {outcome.engine}"
    ]
    rate = s["successes"] / s["episodes"] if s["episodes"] else 0.0
    lines.append(f"  success {s['successes']}/{s['episodes']} ({rate:.2f}; "
                 f"{spec.success.describe()}) over {len(s['cells'])} cells")
    if outcome.errors:
        lines.append(f"  {outcome.errors} episodes failed with an error (see the error column)")
    lines.append(f"  outputs in {outcome.out}/: {', '.join(sorted(outcome.files))}")
    return "\n".join(lines)


def handle(args: argparse.Namespace) -> int:
    """Run the sweep; bad input raises ConfigError (exit 2), Ctrl-C keeps what finished."""
    from freegait.sweep import SweepInterruptedError, load_sweep, run_sweep

    spec = load_sweep(Path(args.sweep))
    try:
        outcome = run_sweep(spec, args.out, engine=args.engine, workers=args.workers,
                            address=args.address, force=args.force, progress=not args.quiet)
    except SweepInterruptedError as exc:
        print(f"freegait: {exc}", file=sys.stderr)
        return EXIT_INTERRUPTED
    if not args.quiet:
        print(format_outcome(outcome, spec))
    return EXIT_FAILURE if outcome.errors else EXIT_OK
