"""Sweep files: a base scenario, axes over scenario fields, and what counts as a success.

The format (the full reference is in ``docs/sweeps.md``)::

    name = "density"                    # optional; default: the file name
    base = "straight.toml"              # a scenario file, relative to this file, or
    [base]                              #   an inline table in the scenario format
    duration = 10.0
    [[base.commands]]
    t = 0.0
    radius = inf
    [axes]                              # dotted scenario fields -> values (in this order)
    "terrain.density" = [0.0, 0.1, 0.2]
    "terrain.seed" = { range = [0, 30] }          # or "range(30)", or { range = 30 }
    "commands" = [[{ t = 0, radius = inf }], [{ t = 0, radius = 0.5 }]]
    [labels]                            # optional labels of an axis's values
    commands = ["straight", "turn"]
    [success]                           # optional; defaults shown
    distance_m = 1.0                    # the body must travel at least this far [m]
    no_fall = true                      # and never fall
    not_stalled = true                  # and not be stalled at the end
    [summary]                           # optional; defaults shown
    replicates = ["terrain.seed"]       # axes pooled in a cell (default: names ending in seed)
    bootstrap_resamples = 2000
    bootstrap_seed = 0

Errors are :class:`~freegait.errors.ConfigError` naming the field (``axes.terrain.density``).
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from freegait.errors import ConfigError

_TOP_KEYS = ("name", "base", "axes", "labels", "success", "summary")
_SUCCESS_KEYS = ("distance_m", "no_fall", "not_stalled")
_SUMMARY_KEYS = ("replicates", "bootstrap_resamples", "bootstrap_seed")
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
        for key in raw:
            if key not in _AXIS_TABLE_KEYS:
                raise SweepError(
                    f"{where}.{key}", f"unknown field; allowed: {', '.join(_AXIS_TABLE_KEYS)}"
                )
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


# ---- the sweep ----------------------------------------------------------------------------
@dataclass(frozen=True)
class SuccessCriteria:
    """What makes an episode a success.

    Attributes:
        distance_m: least distance [m] the body must travel (``metrics["distance_m"]``).
        no_fall: no fall (``falls == 0``).
        not_stalled: not stalled at the end (``stalled`` false).
    """

    distance_m: float = 1.0
    no_fall: bool = True
    not_stalled: bool = True

    def __call__(self, metrics: Mapping[str, Any] | None) -> bool:
        if metrics is None:
            return False
        if metrics.get("distance_m", 0.0) < self.distance_m:
            return False
        if self.no_fall and metrics.get("falls", 0) != 0:
            return False
        return not (self.not_stalled and metrics.get("stalled", False))

    def describe(self) -> str:
        parts = [f"distance >= {self.distance_m:g} m"]
        if self.no_fall:
            parts.append("no fall")
        if self.not_stalled:
            parts.append("not stalled")
        return ", ".join(parts)


@dataclass(frozen=True)
class SweepSpec:
    """A parsed and checked sweep file.

    Attributes:
        name: the sweep's name.
        base: the base scenario as parsed TOML (axes override its fields).
        base_path: the file scenario paths (robot files) resolve against: the base scenario
            file, or the sweep file for an inline ``[base]``; ``None`` for text.
        axes: the axes, in file order (the grid's order: the last axis varies fastest).
        success: the success criteria.
        replicates: names of the axes pooled within a summary cell.
        bootstrap_resamples: resamples of the bootstrap intervals.
        bootstrap_seed: seed of the bootstrap's ``numpy.random.Generator``.
        source: the sweep file's text.
        source_path: the sweep file, if any.
    """

    name: str
    base: Mapping[str, Any]
    base_path: str | None
    axes: tuple[Axis, ...]
    success: SuccessCriteria = field(default_factory=SuccessCriteria)
    replicates: tuple[str, ...] = ()
    bootstrap_resamples: int = 2000
    bootstrap_seed: int = 0
    source: str = ""
    source_path: str | None = None

    @property
    def n_episodes(self) -> int:
        return math.prod(len(a.values) for a in self.axes)

    @property
    def cell_axes(self) -> tuple[Axis, ...]:
        """The axes that are not replicates: one summary cell per combination of them."""
        return tuple(a for a in self.axes if a.name not in self.replicates)

    @property
    def base_key(self) -> str:
        """Canonical text of the base scenario (part of every episode id)."""
        return canonical_json(self.base)

    @property
    def sweep_hash(self) -> str:
        """Identity of the set of episodes: the base scenario and every axis's values.

        The name, labels, success criteria and summary options are not part of it: changing
        them and rerunning rewrites the summaries without rerunning any episode.
        """
        return short_hash(
            {"base": self.base, "axes": [[a.name, list(a.values)] for a in self.axes]}, 32
        )


def _bool(value: Any, where: str) -> bool:
    if not isinstance(value, bool):
        raise SweepError(where, f"must be true or false, got {value!r}")
    return value


def _table(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise SweepError(where, f"must be a table, got {value!r}")
    return value


def _check_keys(table: Mapping[str, Any], allowed: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in allowed:
            name = f"{where}.{key}" if where else str(key)
            raise SweepError(name, f"unknown field; allowed: {', '.join(allowed)}")


def _read_toml(path: Path, what: str) -> tuple[str, dict[str, Any]]:
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SweepError(what, f"no such file: {path}") from None
    except IsADirectoryError:
        raise SweepError(what, f"is a directory, not a TOML file: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SweepError(what, f"cannot read {path}: {exc}") from None
    try:
        return text, tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SweepError(what, f"invalid TOML in {path}: {exc}") from None


def sweep_from_dict(
    data: Mapping[str, Any], source: str = "", source_path: str | Path | None = None
) -> SweepSpec:
    """Build a :class:`SweepSpec` from a parsed sweep file (the grid is checked separately,
    by :func:`freegait.sweep.grid.build_scenarios`)."""
    _check_keys(data, _TOP_KEYS, "")
    path = Path(source_path) if source_path is not None else None
    here = path.parent if path is not None else Path()

    name = data.get("name", path.stem if path is not None else "sweep")
    if not isinstance(name, str) or not name:
        raise SweepError("name", f"must be a non-empty string, got {name!r}")

    if "base" not in data:
        raise SweepError(
            "base", "missing; give base = \"scenario.toml\" or an inline [base] scenario table"
        )
    raw_base = data["base"]
    if isinstance(raw_base, str):
        base_file = here / raw_base
        _, base = _read_toml(base_file, "base")
        base_path: str | None = str(base_file)
    elif isinstance(raw_base, Mapping):
        base, base_path = dict(raw_base), (str(path) if path is not None else None)
    else:
        raise SweepError(
            "base", f"must be a scenario file name or a [base] table, got {raw_base!r}"
        )

    if "axes" not in data:
        raise SweepError("axes", "missing; give an [axes] table of scenario fields and values")
    axes_table = _table(data["axes"], "axes")
    labels = _table(data.get("labels", {}), "labels")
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

    success_table = _table(data.get("success", {}), "success")
    _check_keys(success_table, _SUCCESS_KEYS, "success")
    distance = success_table.get("distance_m", 1.0)
    if not is_number(distance) or not math.isfinite(distance) or distance < 0:
        raise SweepError("success.distance_m", f"must be a number >= 0 [m], got {distance!r}")
    success = SuccessCriteria(
        distance_m=float(distance),
        no_fall=_bool(success_table.get("no_fall", True), "success.no_fall"),
        not_stalled=_bool(success_table.get("not_stalled", True), "success.not_stalled"),
    )

    summary = _table(data.get("summary", {}), "summary")
    _check_keys(summary, _SUMMARY_KEYS, "summary")
    if "replicates" in summary:
        reps = summary["replicates"]
        if not isinstance(reps, list) or not all(isinstance(r, str) for r in reps):
            raise SweepError("summary.replicates", f"must be a list of axis names, got {reps!r}")
        for r in reps:
            if r not in names:
                raise SweepError("summary.replicates", f"no axis {r!r}; axes: {', '.join(names)}")
        replicates = tuple(reps)
    else:
        replicates = tuple(n for n in names if n.split(".")[-1].endswith("seed"))
    resamples = summary.get("bootstrap_resamples", 2000)
    if not isinstance(resamples, int) or isinstance(resamples, bool) or resamples < 100:
        raise SweepError(
            "summary.bootstrap_resamples", f"must be an integer >= 100, got {resamples!r}"
        )
    bseed = summary.get("bootstrap_seed", 0)
    if not isinstance(bseed, int) or isinstance(bseed, bool) or bseed < 0:
        raise SweepError("summary.bootstrap_seed", f"must be an integer >= 0, got {bseed!r}")

    return SweepSpec(
        name=name,
        base=base,
        base_path=base_path,
        axes=axes,
        success=success,
        replicates=replicates,
        bootstrap_resamples=resamples,
        bootstrap_seed=bseed,
        source=source,
        source_path=str(path) if path is not None else None,
    )


def _overlaps(a: tuple[str | int, ...], b: tuple[str | int, ...]) -> bool:
    n = min(len(a), len(b))
    return a[:n] == b[:n]


def load_sweep(path_or_text: str | Path) -> SweepSpec:
    """Load a sweep from a file path or from TOML text (same rule as ``load_scenario``:
    a :class:`~pathlib.Path`, or a string without a newline or ``=``, is a file)."""
    if isinstance(path_or_text, Path) or ("\n" not in path_or_text and "=" not in path_or_text):
        path: Path | None = Path(path_or_text)
        text, data = _read_toml(path, "sweep")
    else:
        path, text = None, path_or_text
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise SweepError("sweep", f"invalid TOML: {exc}") from None
    return sweep_from_dict(data, source=text, source_path=path)
