"""``freegait sweep SWEEP --out DIR``: a parameter sweep (docs/sweeps.md); resumable."""

from __future__ import annotations

import argparse
from typing import Any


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


def handle(args: argparse.Namespace) -> int:
    from freegait.sweep import sweep_command

    code: int = sweep_command(args)
    return code
