"""Option types of the benchmark scripts: a bad value is one argparse error line, exit 2."""

from __future__ import annotations

import argparse
import tomllib
from collections.abc import Callable
from typing import Any


def positive(text: str) -> float:
    """A number > 0 (NaN refused)."""
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def non_negative(text: str) -> float:
    """A number >= 0 (NaN refused)."""
    value = float(text)
    if not value >= 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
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


def seed_list(text: str) -> list[int]:
    """Seeds from ``"1-20"``, ``"12"`` or a comma list of both (``"12,55,60-62"``)."""
    bad = argparse.ArgumentTypeError(
        f"{text!r}: expected seeds and ranges such as 1-20 or 12,55,60-62"
    )
    seeds: list[int] = []
    for part in text.split(","):
        first, _, last = part.strip().partition("-")
        try:
            low, high = int(first), int(last or first)
        except ValueError:
            raise bad from None
        if low < 0 or high < low:
            raise bad
        seeds += range(low, high + 1)
    return seeds


def controller_setting(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` with a TOML value, as an argparse type."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip():
        raise argparse.ArgumentTypeError(f"must be KEY=VALUE, got {text!r}")
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError as exc:
        raise argparse.ArgumentTypeError(f"{key.strip()}: not a TOML value: {value!r}") from exc
    return key.strip(), parsed


def check_controller(parser: argparse.ArgumentParser, settings: dict[str, Any]) -> None:
    """Refuse ``--set`` settings that are no valid ``[controller]`` table: one error line
    naming the field, exit 2, before any episode runs."""
    from freegait.controller.config import ControllerConfig
    from freegait.errors import FreegaitError

    def refuse(why: str) -> None:
        parser.exit(2, f"{parser.prog}: error: argument --set: {why}\n")

    for key in settings:
        if key not in ControllerConfig.field_names():
            refuse(f"controller.{key}: not a controller setting (docs/scenarios.md)")
    try:
        ControllerConfig(**settings)
    except FreegaitError as exc:
        refuse(str(exc))


def density(text: str) -> float:
    """A share of holes in [0, 1)."""
    value = float(text)
    if not 0.0 <= value < 1.0:
        raise argparse.ArgumentTypeError(f"must be in [0, 1), got {text}")
    return value
