"""What the subcommands share: exit codes, one-line messages, loading a scenario."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

from freegait.errors import FreegaitError

if TYPE_CHECKING:
    from freegait.scenario import Scenario

EXIT_OK = 0
EXIT_FAILURE = 1
EXIT_BAD_INPUT = 2
#: Exit code of a command stopped by Ctrl-C (128 + SIGINT).
EXIT_INTERRUPTED = 130


class BadInputError(Exception):
    """Any freegait error while loading input: always exit code 2."""


def load(path: str) -> Scenario:
    """The scenario in file ``path``; any error is bad input."""
    from freegait.scenario import load_scenario

    try:
        return load_scenario(Path(path))
    except FreegaitError as exc:
        raise BadInputError(str(exc)) from exc


def error(message: object) -> None:
    """``freegait: error: <message>`` on stderr, always one line."""
    text = " ".join(str(message).split())
    print(f"freegait: error: {text}", file=sys.stderr)


def notice(message: str) -> None:
    print(f"freegait: {message}", file=sys.stderr)
