"""Per-cell statistics of a sweep: success rates with Wilson intervals, bootstrap medians.

A *cell* is one combination of the values of the non-replicate axes; the replicate axes
(by default those whose name ends in ``seed``) are pooled within it.

- Success: no fall and no stall (:func:`freegait.metrics.success`, the one definition used
  everywhere), and the sweep's own least distance (``[success] distance_m``).
- Success rate ``k / n`` with the Wilson score interval at 95 % (``z = 1.959964``):
  ``(p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)``.
- Medians of metrics with percentile-bootstrap 95 % intervals: ``B`` resamples with
  replacement of the cell's values, the median of each, and the ``B * 0.025``-th and
  ``B * 0.975``-th order statistics of those medians. Every cell and metric draws from its
  own ``numpy.random.default_rng([bootstrap_seed, cell, metric])``, so the intervals do not
  depend on the order the episodes ran in.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from freegait.metrics import success
from freegait.sweep.grid import Episode
from freegait.sweep.spec import SweepSpec

#: z of a two-sided 95 % normal interval.
Z95 = 1.959963984540054
#: Metrics summarised by their median (those an episode's metrics lack are skipped).
SUMMARY_METRICS = (
    "mean_speed_mps",
    "min_stability_margin_m",
    "longitudinal_margin_min_m",
    "energy_margin_min_m",
    "duty_factor",
    "tracking_error_max_m",
    "heading_error_max_rad",
    "transition_accel_peak_mps2",
    "steady_accel_p95_mps2",
    "transition_tracking_error_m",
    "tripod_share",
)
_SHORT = {
    "mean_speed_mps": "speed [m/s]",
    "min_stability_margin_m": "min margin [m]",
    "longitudinal_margin_min_m": "long. margin [m]",
    "energy_margin_min_m": "energy margin [m]",
    "duty_factor": "duty factor",
    "tracking_error_max_m": "tracking err. [m]",
    "heading_error_max_rad": "heading err. [rad]",
    "transition_accel_peak_mps2": "change accel. [m/s^2]",
    "steady_accel_p95_mps2": "steady accel. [m/s^2]",
    "transition_tracking_error_m": "change tracking [m]",
    "tripod_share": "tripod share",
}


def wilson_interval(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion; ``(0, 1)`` when ``n == 0``."""
    if n <= 0:
        return 0.0, 1.0
    p = successes / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    lo = 0.0 if successes == 0 else max(0.0, centre - half)
    hi = 1.0 if successes == n else min(1.0, centre + half)
    return lo, hi


def bootstrap_median(
    values: Sequence[float], rng: np.random.Generator, resamples: int = 2000,
    level: float = 0.95,
) -> tuple[float, float, float]:
    """``(median, low, high)``: the median and its percentile-bootstrap interval."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        raise ValueError("no values")
    median = float(np.median(x))
    idx = rng.integers(0, x.size, size=(resamples, x.size))
    meds = np.sort(np.median(x[idx], axis=1))
    alpha = (1.0 - level) / 2.0
    lo = meds[math.floor(alpha * resamples)]
    hi = meds[math.ceil((1.0 - alpha) * resamples) - 1]
    return median, float(lo), float(hi)


def _number(value: Any) -> float | None:
    if value == "inf":
        return math.inf
    if value == "-inf":
        return -math.inf
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return None if math.isnan(value) else float(value)


def _cell_medians(
    spec: SweepSpec, metrics: Sequence[Mapping[str, Any] | None], metric_keys: Sequence[str],
    cell_index: int,
) -> dict[str, Any]:
    """Median and bootstrap interval of each metric over one cell's episodes."""
    out: dict[str, Any] = {}
    for m_index, name in enumerate(metric_keys):
        raw = [_number(m.get(name)) for m in metrics if m]
        vals = [v for v in raw if v is not None]
        if not vals:
            out[name] = {"n": 0, "median": None, "ci95": None}
            continue
        rng = np.random.default_rng([spec.bootstrap_seed, cell_index, m_index])
        med, blo, bhi = bootstrap_median(vals, rng, spec.bootstrap_resamples)
        out[name] = {"n": len(vals), "median": med, "ci95": [blo, bhi]}
    return out


def summarize(
    spec: SweepSpec, episodes: Sequence[Episode], records: Mapping[str, Mapping[str, Any]]
) -> dict[str, Any]:
    """The summary of a finished sweep (the content of ``summary.json``)."""
    cell_axes = spec.cell_axes
    cell_pos = [spec.axes.index(a) for a in cell_axes]
    members: dict[tuple[int, ...], list[Episode]] = {}
    for e in episodes:
        members.setdefault(tuple(e.choice[k] for k in cell_pos), []).append(e)
    metric_keys = [
        k for k in SUMMARY_METRICS
        if any((records.get(e.id) or {}).get("metrics") and k in records[e.id]["metrics"]
               for e in episodes)
    ]
    cells = []
    order = itertools.product(*(range(len(a.values)) for a in cell_axes))
    for cell_index, key in enumerate(order):
        eps = members.get(tuple(key), [])
        recs = [records.get(e.id) for e in eps]
        metrics = [r.get("metrics") if r else None for r in recs]
        ok = sum(1 for m in metrics if episode_success(spec, m))
        n = len(eps)
        lo, hi = wilson_interval(ok, n)
        cell: dict[str, Any] = {
            "values": {a.name: a.column_value(i) for a, i in zip(cell_axes, key, strict=True)},
            "n": n,
            "errors": sum(1 for r in recs if r is None or r.get("error")),
            "successes": ok,
            "success_rate": ok / n if n else None,
            "success_ci95": [lo, hi],
            "metrics": {},
        }
        cell["metrics"] = _cell_medians(spec, metrics, metric_keys, cell_index)
        cells.append(cell)
    total_ok = sum(c["successes"] for c in cells)
    return {
        "name": spec.name,
        "sweep_hash": spec.sweep_hash,
        "episodes": len(episodes),
        "successes": total_ok,
        "errors": sum(c["errors"] for c in cells),
        "axes": [{"name": a.name, "values": [a.column_value(i) for i in range(len(a.values))],
                  "x": [float(v) for v in a.values] if a.numeric else None}
                 for a in spec.axes],
        "cell_axes": [a.name for a in cell_axes],
        "replicate_axes": list(spec.replicates),
        "success_criteria": {
            "distance_m": spec.success.distance_m,
            "no_fall": spec.success.no_fall,
            "not_stalled": spec.success.not_stalled,
        },
        "statistics": {
            "success_ci": "Wilson score interval, 95 %",
            "median_ci": f"percentile bootstrap, 95 %, {spec.bootstrap_resamples} resamples, "
                         f"numpy default_rng([{spec.bootstrap_seed}, cell, metric])",
        },
        "metrics": metric_keys,
        "cells": cells,
    }


def episode_success(spec: SweepSpec, metrics: Mapping[str, Any] | None) -> bool:
    """No fall and no stall (:func:`freegait.metrics.success`) and the sweep's criteria."""
    decoded = _decoded(metrics)
    return success(decoded) and spec.success(decoded)


def _decoded(metrics: Mapping[str, Any] | None) -> dict[str, Any] | None:
    if metrics is None:
        return None
    return {k: (_number(v) if v in ("inf", "-inf") else v) for k, v in metrics.items()}


def _fmt(x: float | None, digits: int = 3) -> str:
    if x is None:
        return "-"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return f"{x:.{digits}f}"


def summary_markdown(summary: Mapping[str, Any]) -> str:
    """``summary.md``: a table of the cells."""
    crit = summary["success_criteria"]
    # No fall and no stall are always required (freegait.metrics.success).
    parts = ["no fall", "not stalled", f"distance >= {crit['distance_m']:g} m"]
    reps = summary["replicate_axes"]
    lines = [
        f"# Sweep `{summary['name']}`",
        "",
        f"{summary['episodes']} episodes, {summary['successes']} successes"
        + (f", {summary['errors']} failed to run" if summary["errors"] else "")
        + f". Success: {', '.join(parts)}.",
        "",
        "Per cell of "
        + (", ".join(f"`{a}`" for a in summary["cell_axes"]) or "the whole sweep")
        + (f", pooling {', '.join(f'`{r}`' for r in reps)}" if reps else "")
        + ": success rate with its Wilson 95 % interval; medians with percentile-bootstrap "
        "95 % intervals in brackets.",
        "",
    ]
    header = [*summary["cell_axes"], "n", "success"]
    header += [_SHORT.get(k, k) for k in summary["metrics"]]
    lines.append("| " + " | ".join(header) + " |")
    lines.append("|" + "|".join("---" for _ in header) + "|")
    for cell in summary["cells"]:
        rate = cell["success_rate"]
        lo, hi = cell["success_ci95"]
        row = [cell["values"][a] for a in summary["cell_axes"]]
        row += [str(cell["n"]), f"{_fmt(rate, 2)} [{lo:.2f}, {hi:.2f}]"]
        for k in summary["metrics"]:
            m = cell["metrics"][k]
            if m["median"] is None:
                row.append("-")
            else:
                row.append(f"{_fmt(m['median'])} [{_fmt(m['ci95'][0])}, {_fmt(m['ci95'][1])}]")
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    return "\n".join(lines)

