"""``freegait results``: regenerate docs/results.md from its sweeps (long; resumable)."""

from __future__ import annotations

import argparse
from typing import Any

from freegait.cli._common import EXIT_OK


def register(sub: Any) -> None:
    p = sub.add_parser("results", help="regenerate docs/results.md (long: sweeps)")
    p.add_argument("--out", default="docs/results.md", metavar="PATH",
                   help="the page to write (default: docs/results.md)")
    p.add_argument("--work", default="out/results", metavar="DIR",
                   help="where the sweeps keep their episodes (resumable)")
    p.add_argument("--seeds", type=int, default=30, metavar="N",
                   help="terrains per cell of the gait comparison (default 30)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="parallel episodes (default: all cores)")
    p.add_argument("--no-mujoco", action="store_true",
                   help="run the studies on the kinematic simulator only")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    from freegait.results import ResultsConfig, write_results
    from freegait.sweep.benchmark import register_sweep_benchmark

    register_sweep_benchmark()

    cfg = ResultsConfig(seeds=args.seeds, workers=args.workers, mujoco=not args.no_mujoco)
    path = write_results(args.out, args.work, cfg, progress=not args.quiet)
    print(f"freegait: results written to {path}")
    return EXIT_OK
