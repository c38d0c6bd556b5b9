"""The ``freegait`` command: run scenarios and the demo, list robots, check files, sweeps.

Exit codes: 0 success; 1 a failure while simulating; 2 bad input (a malformed scenario or
robot file, an unknown field, a missing file, a usage error), reported as one line
``freegait: error: <field>: <message>`` with nothing written to the output directory.

Each subcommand is one module of this package exposing ``register(subparsers)``, which adds
its parser and sets ``handler`` (``args -> exit code``) as its default; :data:`COMMANDS`
lists them in the order ``freegait --help`` shows them.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from types import ModuleType

from freegait.cli import bench, check, demo, drive, results, robot, robots, run, sweep
from freegait.cli._common import (
    EXIT_BAD_INPUT,
    EXIT_FAILURE,
    EXIT_INTERRUPTED,
    BadInputError,
    error,
)
from freegait.errors import ConfigError, FreegaitError

#: The subcommand modules, in help order; a new command is one module and one name here.
COMMANDS: tuple[ModuleType, ...] = (run, demo, drive, check, robots, robot, sweep, bench, results)


def parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    top = argparse.ArgumentParser(
        prog="freegait",
        description="Free-gait control of multi-legged robots (Porta & Celaya): "
        "run scenarios, the demo, and check scenario files.",
    )
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in COMMANDS:
        module.register(sub)
    return top


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``freegait`` command; returns the exit code."""
    if not os.environ.get("DISPLAY"):
        # Offscreen MuJoCo rendering needs EGL without a display; set before mujoco loads.
        os.environ.setdefault("MUJOCO_GL", "egl")
    try:
        args = parser().parse_args(argv)
    except SystemExit as exc:  # argparse: usage errors exit 2, --help exits 0
        return int(exc.code) if isinstance(exc.code, int) else EXIT_BAD_INPUT
    try:
        code: int = args.handler(args)
        return code
    except (BadInputError, ConfigError) as exc:
        error(exc)
        return EXIT_BAD_INPUT
    except FreegaitError as exc:
        error(exc)
        return EXIT_FAILURE
    except KeyboardInterrupt:
        error("interrupted; no outputs were written")
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_FAILURE
