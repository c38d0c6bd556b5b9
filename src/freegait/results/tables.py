"""Tables and numbers of the results page, from sweep summaries."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np


def _cells(summary: Mapping[str, Any], **values: str) -> list[Mapping[str, Any]]:
    return [c for c in summary["cells"] if all(c["values"].get(k) == v for k, v in values.items())]


def _cell(summary: Mapping[str, Any], **values: str) -> Mapping[str, Any]:
    found = _cells(summary, **values)
    if len(found) != 1:
        raise KeyError(f"{len(found)} cells match {values}")
    return found[0]


def _median(cell: Mapping[str, Any], metric: str, scale: float = 1.0, digits: int = 3) -> str:
    m = cell["metrics"].get(metric)
    if not m or m["median"] is None:
        return "-"
    lo, hi = m["ci95"]
    return f"{scale * m['median']:.{digits}f} [{scale * lo:.{digits}f}, {scale * hi:.{digits}f}]"


def _rate(cell: Mapping[str, Any]) -> str:
    lo, hi = cell["success_ci95"]
    return f"{cell['success_rate']:.2f} [{lo:.2f}, {hi:.2f}]"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


def _fmt(value: Any, digits: int = 3) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{float(value):.{digits}f}"


def _num(value: float) -> str:
    from freegait.sweep.spec import format_value

    return format_value(value)
