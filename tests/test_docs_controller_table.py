"""The `[controller]` table of docs/scenarios.md lists every controller field with its default.

A user reads the defaults there; a field added to ``ControllerConfig`` or a default changed
in the code must show in the table.
"""

from __future__ import annotations

import re
from dataclasses import fields
from pathlib import Path

from freegait.controller import ControllerConfig

DOC = Path(__file__).resolve().parents[1] / "docs" / "scenarios.md"


def _rows() -> dict[str, str]:
    """Field name -> the default column, from the `[controller]` section's table."""
    text = DOC.read_text(encoding="utf-8")
    section = text.split("## `[controller]`", 1)[1].split("\n## ", 1)[0]
    rows: dict[str, str] = {}
    for line in section.splitlines():
        match = re.match(r"\| `(\w+)` \| ([^|]+) \|", line)
        if match:
            assert match.group(1) not in rows, f"{match.group(1)} listed twice"
            rows[match.group(1)] = match.group(2).strip()
    return rows


def _written(value: object) -> str:
    """A default as the table writes it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'`"{value}"`'
    return repr(value)


def test_every_controller_field_is_listed_in_order() -> None:
    assert list(_rows()) == [f.name for f in fields(ControllerConfig)]


def test_every_listed_default_is_the_codes() -> None:
    rows = _rows()
    for f in fields(ControllerConfig):
        if f.default is None:
            # Chosen elsewhere (the robot's height, the gait's duty factor): said in words.
            assert rows[f.name].startswith("the "), f.name
        else:
            assert rows[f.name] == _written(f.default), f.name
