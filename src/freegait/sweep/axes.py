"""The axes of a sweep: dotted scenario fields and their values, checked one axis at a time.

An axis is written in ``[axes]`` as a list of values, a range table (``{ range = [0, 30] }``)
or ``"range(N)"`` text, or a table ``{ values = [...], labels = [...] }``; see
``docs/sweeps.md``.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from freegait import validation as v
from freegait.errors import ConfigError

_AXIS_TABLE_KEYS = ("values", "range", "labels")
_RANGE_TEXT = re.compile(r"^\s*range\(\s*([^()]*)\)\s*$")
_PATH_PIECE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\[\d+\])*")
_PATH_TOKEN = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")

#: Longest grid a sweep file may describe (a typo such as range(1e9) is refused early).
MAX_EPISODES = 1_000_000


class SweepError(ConfigError):
    """A malformed sweep file."""


# ---- canonical forms ----------------------------------------------------------------------
def canonical_json(value: Any) -> str:
    """Stable JSON of parsed TOML (sorted keys; inf, -inf and -0.0 kept apart)."""
    return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str)


def short_hash(value: Any, length: int = 16) -> str:
    """Hex SHA-256 prefix of :func:`canonical_json` of ``value``."""
    return hashlib.sha256(canonical_json(value).encode("utf-8")).hexdigest()[:length]


def format_value(value: Any) -> str:
    """The text of a scalar value in tables and file names (``repr`` of floats, ``inf``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    return str(value)


def is_scalar(value: Any) -> bool:
    return isinstance(value, (bool, int, float, str))


def is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


# ---- axes ---------------------------------------------------------------------------------
def parse_path(name: str, where: str) -> tuple[str | int, ...]:
    """``"terrain.base.amplitude"`` -> ``("terrain", "base", "amplitude")``;
    ``"commands[1].radius"`` -> ``("commands", 1, "radius")``."""
    parts: list[str | int] = []
    for piece in name.split("."):
        if not _PATH_PIECE.fullmatch(piece):
            raise SweepError(
                where,
                f"{name!r} is not a scenario field name (dotted names, e.g. terrain.density or "
                "commands[1].radius)",
            )
        for match in _PATH_TOKEN.finditer(piece):
            parts.append(match.group(1) if match.group(1) is not None else int(match.group(2)))
    return tuple(parts)


@dataclass(frozen=True)
class Axis:
    """One axis of the grid.

    Attributes:
        name: the dotted scenario field (``"terrain.density"``).
        path: ``name`` split into keys and list indices.
        values: the values, in order.
        labels: one unique text per value (the value itself for scalars, else the index or
            the given label); used in ``results.csv``, the summaries and the plots.
    """

    name: str
    path: tuple[str | int, ...]
    values: tuple[Any, ...]
    labels: tuple[str, ...]

    @property
    def numeric(self) -> bool:
        """All values are numbers (not booleans): plotted on a numeric x axis."""
        return all(is_number(v) for v in self.values)

    @property
    def scalar(self) -> bool:
        return all(is_scalar(v) for v in self.values)

    def column_value(self, i: int) -> str:
        """The text of value ``i`` in ``results.csv``."""
        value = self.values[i]
        return format_value(value) if is_scalar(value) else self.labels[i]


def _range_values(spec: Any, where: str) -> list[int]:
    bounds = spec if isinstance(spec, list) else [spec]
    if not 1 <= len(bounds) <= 3 or not all(
        isinstance(b, int) and not isinstance(b, bool) for b in bounds
    ):
        raise SweepError(
            where, f"a range takes 1 to 3 integers (stop, or start, stop[, step]), got {spec!r}"
        )
    if len(bounds) == 3 and bounds[2] == 0:
        raise SweepError(where, "range step must not be 0")
    r = range(*bounds)
    if len(r) > MAX_EPISODES:
        raise SweepError(where, f"range of {len(r)} values; at most {MAX_EPISODES}")
    return list(r)


def _range_from_text(text: str, where: str) -> list[int]:
    match = _RANGE_TEXT.match(text)
    if match is None:
        raise SweepError(
            where, f"must be a list of values, a range table or \"range(N)\", got {text!r}"
        )
    try:
        bounds = [int(b) for b in match.group(1).split(",")]
    except ValueError:
        raise SweepError(where, f"range() takes 1 to 3 integers, got {text!r}") from None
    return _range_values(bounds, where)


def _axis_values(raw: Any, where: str) -> tuple[list[Any], list[Any] | None]:
    """The values (and labels, if the axis table gives them) of one axis entry."""
    if isinstance(raw, list):
        return raw, None
    if isinstance(raw, str):
        return _range_from_text(raw, where), None
    if isinstance(raw, Mapping):
        v.check_keys(raw, _AXIS_TABLE_KEYS, where, error=SweepError)
        if ("values" in raw) == ("range" in raw):
            raise SweepError(where, "give either values = [...] or range = [start, stop]")
        labels = raw.get("labels")
        if "range" in raw:
            return _range_values(raw["range"], f"{where}.range"), labels
        values = raw["values"]
        if not isinstance(values, list):
            raise SweepError(f"{where}.values", f"must be a list, got {values!r}")
        return values, labels
    raise SweepError(
        where, f"must be a list of values, a range table or \"range(N)\", got {raw!r}"
    )


def _make_axis(name: str, raw: Any, labels: Any) -> Axis:
    where = f"axes.{name}"
    path = parse_path(name, where)
    values, table_labels = _axis_values(raw, where)
    if table_labels is not None:
        if labels is not None:
            raise SweepError(f"labels.{name}", f"labels given twice (also in {where}.labels)")
        labels, label_where = table_labels, f"{where}.labels"
    else:
        label_where = f"labels.{name}"
    if not values:
        raise SweepError(where, "empty axis; give at least one value")
    seen: dict[str, int] = {}
    for i, value in enumerate(values):
        if isinstance(value, float) and math.isnan(value):
            raise SweepError(f"{where}[{i}]", "NaN is not allowed")
        key = canonical_json(value)
        if key in seen:
            raise SweepError(
                f"{where}[{i}]", f"repeats value [{seen[key]}] ({format_value(value)}); "
                "every value of an axis must differ"
            )
        seen[key] = i
    if labels is not None and all(is_scalar(v) for v in values):
        raise SweepError(
            label_where, "only axes of tables or lists (such as commands) take labels; "
            "numbers, strings and booleans are shown as themselves"
        )
    if labels is None:
        texts = [format_value(v) if is_scalar(v) else str(i) for i, v in enumerate(values)]
    else:
        if not isinstance(labels, list) or not all(isinstance(t, str) and t for t in labels):
            raise SweepError(label_where, f"must be a list of non-empty strings, got {labels!r}")
        if len(labels) != len(values):
            raise SweepError(
                label_where, f"gives {len(labels)} labels for {len(values)} values of {name}"
            )
        texts = list(labels)
    if len(set(texts)) != len(texts):
        raise SweepError(label_where, f"labels must differ, got {texts!r}")
    return Axis(name=name, path=path, values=tuple(values), labels=tuple(texts))


def _flatten_axes(table: Mapping[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """``[axes]`` entries as (dotted name, raw value); bare dotted keys make nested tables."""
    out: list[tuple[str, Any]] = []
    for key, raw in table.items():
        name = f"{prefix}.{key}" if prefix else str(key)
        is_axis_table = isinstance(raw, Mapping) and (
            not raw or all(k in _AXIS_TABLE_KEYS for k in raw)
            or any(k in ("values", "range") for k in raw)
        )
        if isinstance(raw, Mapping) and not is_axis_table:
            out.extend(_flatten_axes(raw, name))
        else:
            out.append((name, raw))
    return out


def _overlaps(a: tuple[str | int, ...], b: tuple[str | int, ...]) -> bool:
    n = min(len(a), len(b))
    return a[:n] == b[:n]


def axes_from_tables(axes_raw: Any, labels_raw: Any) -> tuple[Axis, ...]:
    """The axes of ``[axes]`` and ``[labels]``, in file order, each checked on its own."""
    axes_table = v.table(axes_raw, "axes", error=SweepError)
    labels = v.table(labels_raw, "labels", error=SweepError)
    entries = _flatten_axes(axes_table)
    if not entries:
        raise SweepError("axes", "empty; give at least one axis, e.g. \"terrain.seed\" = "
                                 "{ range = [0, 30] }")
    names = [n for n, _ in entries]
    for key in labels:
        if key not in names:
            raise SweepError(f"labels.{key}", f"no such axis; axes: {', '.join(names)}")
    axes = tuple(_make_axis(n, raw, labels.get(n)) for n, raw in entries)
    for i, a in enumerate(axes):
        for b in axes[:i]:
            if _overlaps(a.path, b.path):
                raise SweepError(f"axes.{a.name}", f"overlaps axis {b.name}; axes must set "
                                                   "different fields")
    total = math.prod(len(a.values) for a in axes)
    if total > MAX_EPISODES:
        raise SweepError("axes", f"the grid has {total} episodes; at most {MAX_EPISODES}")
    return axes
