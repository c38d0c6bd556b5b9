"""Sweep plots: success rate and median speed against each axis, one line per variant.

One PNG per non-replicate axis with at least two values: two panels (success rate with its
Wilson interval, median speed with its bootstrap interval) against that axis (numeric axes
on a numeric scale, others as categories), one line for each combination of the values of
the other non-replicate axes.
"""

from __future__ import annotations

import io
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from freegait.outputs import write_atomic

DPI = 100
#: Lines drawn per panel at most (further variants are left out, and the title says so).
MAX_LINES = 12


def plot_name(axis: str) -> str:
    """File name of an axis's plot: ``terrain.density`` -> ``terrain_density.png``."""
    return re.sub(r"[^A-Za-z0-9_-]+", "_", axis).strip("_") + ".png"


def _lines(summary: Mapping[str, Any], axis: str) -> list[tuple[str, list[dict[str, Any]]]]:
    others = [a for a in summary["cell_axes"] if a != axis]
    groups: dict[tuple[str, ...], list[dict[str, Any]]] = {}
    for cell in summary["cells"]:
        groups.setdefault(tuple(cell["values"][a] for a in others), []).append(cell)
    out = []
    for key, cells in groups.items():
        label = ", ".join(f"{a} = {v}" for a, v in zip(others, key, strict=True)) or "all"
        out.append((label, cells))
    return out


def plot_axis(summary: Mapping[str, Any], axis: str, path: Path) -> Path:
    """Write the plot of one axis to ``path``."""
    info = next(a for a in summary["axes"] if a["name"] == axis)
    labels = list(info["values"])
    numeric = info.get("x") is not None
    xs = [float(v) for v in info["x"]] if numeric else list(range(len(labels)))
    pos = dict(zip(labels, xs, strict=True))
    lines = _lines(summary, axis)
    fig = Figure(figsize=(10, 4.2), dpi=DPI)
    FigureCanvasAgg(fig)
    ax_s, ax_v = fig.subplots(1, 2)
    speed_key = "mean_speed_mps"
    dodge = (max(xs) - min(xs)) * 0.006 if numeric and len(xs) > 1 else 0.04
    for n, (label, cells) in enumerate(lines[:MAX_LINES]):
        shift = (n - (min(len(lines), MAX_LINES) - 1) / 2) * dodge
        cells = sorted(cells, key=lambda c: pos[c["values"][axis]])
        x = [pos[c["values"][axis]] + shift for c in cells]
        rate = [c["success_rate"] if c["success_rate"] is not None else float("nan")
                for c in cells]
        lo = [r - c["success_ci95"][0] for r, c in zip(rate, cells, strict=True)]
        hi = [c["success_ci95"][1] - r for r, c in zip(rate, cells, strict=True)]
        ax_s.errorbar(x, rate, yerr=[lo, hi], marker="o", capsize=3, label=label)
        med, slo, shi = [], [], []
        for c in cells:
            m = c["metrics"].get(speed_key) or {}
            if m.get("median") is None:
                med.append(float("nan"))
                slo.append(0.0)
                shi.append(0.0)
            else:
                med.append(m["median"])
                slo.append(m["median"] - m["ci95"][0])
                shi.append(m["ci95"][1] - m["median"])
        ax_v.errorbar(x, med, yerr=[slo, shi], marker="o", capsize=3, label=label)
    ax_s.set_ylim(-0.03, 1.03)
    ax_s.set_ylabel("success rate (Wilson 95 % CI)")
    ax_v.set_ylabel("median speed [m/s] (bootstrap 95 % CI)")
    for ax in (ax_s, ax_v):
        ax.set_xlabel(axis)
        ax.grid(True, alpha=0.3)
        if not numeric:
            ax.set_xticks(xs, labels)
    if len(lines) > 1:
        ax_s.legend(fontsize=7, loc="best")
    title = f"sweep {summary['name']}: against {axis}"
    if len(lines) > MAX_LINES:
        title += f" (first {MAX_LINES} of {len(lines)} variants)"
    reps = summary["replicate_axes"]
    if reps:
        title += f"; pooled over {', '.join(reps)}"
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    write_atomic(path, buf.getvalue())
    return path


def plot_summary(summary: Mapping[str, Any], out_dir: Path) -> list[Path]:
    """One plot per non-replicate axis with two or more values; returns the files."""
    files = []
    for info in summary["axes"]:
        if info["name"] in summary["cell_axes"] and len(info["values"]) > 1:
            files.append(plot_axis(summary, info["name"], out_dir / plot_name(info["name"])))
    return files

