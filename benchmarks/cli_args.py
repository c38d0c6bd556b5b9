"""Option types of the benchmark scripts: a bad value is one argparse error line, exit 2."""

from __future__ import annotations

import argparse
from collections.abc import Callable


def positive(text: str) -> float:
    """A number > 0 (NaN refused)."""
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def at_least(least: int) -> Callable[[str], int]:
    """An integer >= ``least``, as an argparse type."""

    def parse(text: str) -> int:
        value = int(text)
        if value < least:
            raise argparse.ArgumentTypeError(f"must be an integer >= {least}, got {text}")
        return value

    parse.__name__ = f"integer >= {least}"
    return parse
