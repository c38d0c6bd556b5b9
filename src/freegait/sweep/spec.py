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

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from freegait import validation as v
from freegait.sweep.axes import (
    MAX_EPISODES,
    Axis,
    SweepError,
    axes_from_tables,
    canonical_json,
    format_value,
    is_number,
    is_scalar,
    short_hash,
)

__all__ = [
    "MAX_EPISODES",
    "Axis",
    "SuccessCriteria",
    "SweepError",
    "SweepSpec",
    "canonical_json",
    "format_value",
    "is_number",
    "is_scalar",
    "load_sweep",
    "short_hash",
    "sweep_from_dict",
]

_TOP_KEYS = ("name", "base", "axes", "labels", "success", "summary")
_SUCCESS_KEYS = ("distance_m", "no_fall", "not_stalled")
_SUMMARY_KEYS = ("replicates", "bootstrap_resamples", "bootstrap_seed")
_E = SweepError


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


def _base(raw: Any, path: Path | None) -> tuple[dict[str, Any], str | None]:
    """The base scenario (parsed TOML) and the file its robot paths resolve against."""
    if isinstance(raw, str):
        base_file = (path.parent if path is not None else Path()) / raw
        return v.read_toml(base_file, "base", error=_E)[1], str(base_file)
    if isinstance(raw, Mapping):
        return dict(raw), (str(path) if path is not None else None)
    raise SweepError("base", f"must be a scenario file name or a [base] table, got {raw!r}")


def _success(f: v.Fields) -> SuccessCriteria:
    return SuccessCriteria(
        distance_m=f.real("distance_m", 1.0, lo=0, unit="m"),
        no_fall=f.boolean("no_fall", True),
        not_stalled=f.boolean("not_stalled", True),
    )


def _replicates(f: v.Fields, names: list[str]) -> tuple[str, ...]:
    if "replicates" not in f:
        return tuple(n for n in names if n.split(".")[-1].endswith("seed"))
    reps = f.get("replicates")
    if not isinstance(reps, list) or not all(isinstance(r, str) for r in reps):
        raise SweepError("summary.replicates", f"must be a list of axis names, got {reps!r}")
    for r in reps:
        if r not in names:
            raise SweepError("summary.replicates", f"no axis {r!r}; axes: {', '.join(names)}")
    return tuple(reps)


def sweep_from_dict(
    data: Mapping[str, Any], source: str = "", source_path: str | Path | None = None
) -> SweepSpec:
    """Build a :class:`SweepSpec` from a parsed sweep file (the axis values are checked
    against the scenario format separately, by :func:`freegait.sweep.grid.check_axes`)."""
    top = v.Fields(data, "", _TOP_KEYS, error=_E)
    path = Path(source_path) if source_path is not None else None
    name = top.text("name", path.stem if path is not None else "sweep")
    base, base_path = _base(
        top.get("base", v.Fields.REQUIRED,
                hint='give base = "scenario.toml" or an inline [base] scenario table'),
        path,
    )
    axes_raw = top.get("axes", v.Fields.REQUIRED,
                       hint="give an [axes] table of scenario fields and values")
    axes = axes_from_tables(axes_raw, top.get("labels", {}))
    summary = top.table("summary", _SUMMARY_KEYS)
    return SweepSpec(
        name=name,
        base=base,
        base_path=base_path,
        axes=axes,
        success=_success(top.table("success", _SUCCESS_KEYS)),
        replicates=_replicates(summary, [a.name for a in axes]),
        bootstrap_resamples=summary.integer("bootstrap_resamples", 2000, lo=100),
        bootstrap_seed=summary.integer("bootstrap_seed", 0, lo=0),
        source=source,
        source_path=str(path) if path is not None else None,
    )


def load_sweep(path_or_text: str | Path) -> SweepSpec:
    """Load a sweep from a file path or from TOML text (same rule as ``load_scenario``:
    a :class:`~pathlib.Path`, or a string without a newline or ``=``, is a file)."""
    text, data, path = v.load_toml_source(path_or_text, "sweep", error=_E)
    return sweep_from_dict(data, source=text, source_path=path)
