"""Sweeps: parameter studies over a base scenario, run in parallel, resumable.

``freegait sweep SWEEP.toml --out DIR`` (:mod:`freegait.cli.sweep`) runs every episode of
the grid (the Cartesian product of the axes) and writes ``DIR/results.csv``,
``DIR/summary.md``, ``DIR/summary.json`` and ``DIR/*.png``. The format, engines, outputs
and statistics are described in ``docs/sweeps.md``.

Python API::

    from freegait.sweep import load_sweep, run_sweep
    outcome = run_sweep(load_sweep("examples/sweep_density.toml"), "out/density", workers=2)
    print(outcome.summary["cells"][0]["success_rate"])
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from freegait.errors import FreegaitError
from freegait.metrics import METRIC_KEYS
from freegait.outputs import decode_number, to_json
from freegait.sweep.engines import ENGINES, default_workers, make_engine
from freegait.sweep.grid import Episode, build_scenario, check_axes, expand, iter_episodes
from freegait.sweep.spec import SweepError, SweepSpec, format_value, load_sweep, sweep_from_dict
from freegait.sweep.store import (
    EPISODES_FILE,
    RESULTS_FILE,
    SweepStore,
)
from freegait.sweep.summary import summarize, summary_markdown
from freegait.terminal_progress import progress_bar

__all__ = [
    "ENGINES",
    "SweepError",
    "SweepInterruptedError",
    "SweepOutcome",
    "SweepSpec",
    "load_sweep",
    "results_table",
    "run_sweep",
    "sweep_from_dict",
]

class SweepInterruptedError(FreegaitError):
    """The sweep was stopped (Ctrl-C) before every episode ran; the finished ones are kept."""

    def __init__(self, done: int, total: int, out: Path) -> None:
        self.done, self.total, self.out = done, total, out
        super().__init__(
            f"interrupted; {done} of {total} episodes are saved in {out / EPISODES_FILE}: "
            "run the same command again to finish the rest"
        )


@dataclass(frozen=True)
class SweepOutcome:
    """What :func:`run_sweep` did.

    Attributes:
        out: the sweep directory.
        total: episodes in the grid.
        ran: episodes run by this call (the others were already done).
        errors: episodes whose simulation raised an error (counted as failures).
        elapsed_s: wall time of this call [s].
        summary: the content of ``summary.json``.
        files: the output files written (name -> path).
        engine: the engine that ran them, described.
    """

    out: Path
    total: int
    ran: int
    errors: int
    elapsed_s: float
    summary: dict[str, Any]
    files: dict[str, Path]
    engine: str = ""


# ---- results table ------------------------------------------------------------------------
def _cell(value: Any) -> str:
    value = decode_number(value)
    if value is None:
        return ""
    return format_value(value)


def results_table(
    spec: SweepSpec, episodes: Sequence[Episode], records: Mapping[str, Mapping[str, Any]]
) -> tuple[list[str], Iterator[list[str]]]:
    """Header and rows of ``results.csv`` in grid order.

    Columns: ``episode`` (the id), ``index`` (grid order), one per axis, ``success``,
    ``error``, the metrics in :data:`freegait.metrics.METRIC_KEYS` order, any other metric
    keys (sorted), and last ``wall_time_s`` (the only column that differs between runs). A
    metric named like an axis is written as ``metrics.<name>``.
    """
    extra: set[str] = set()
    for r in records.values():
        extra.update((r.get("metrics") or {}).keys())
    metric_cols = [k for k in METRIC_KEYS if k != "wall_time_s"]
    metric_cols += sorted(extra - set(METRIC_KEYS))
    axis_names = {a.name for a in spec.axes}
    # A metric named like an axis (the metric "commands" and the axis "commands") is
    # written as "metrics.<name>".
    shown = [f"metrics.{k}" if k in axis_names else k for k in metric_cols]
    header = ["episode", "index", *(a.name for a in spec.axes), "success", "error",
              *shown, "wall_time_s"]

    def rows() -> Iterator[list[str]]:
        for e in episodes:
            r = records[e.id]
            m = r.get("metrics") or {}
            decoded = {k: decode_number(v) for k, v in m.items()} if r.get("metrics") else None
            labels = e.labels(spec.axes)
            yield [
                e.id, str(e.index), *(labels[a.name] for a in spec.axes),
                "true" if spec.success(decoded) else "false",
                r.get("error") or "",
                *(_cell(m.get(k)) for k in metric_cols),
                _cell(r.get("wall_time_s")),
            ]

    return header, rows()


# ---- running ------------------------------------------------------------------------------
def _tasks(
    spec: SweepSpec,
    store: SweepStore,
    running: dict[str, Episode],
    on_record: Callable[[dict[str, Any]], None],
) -> Iterator[tuple[str, Any]]:
    """``(id, scenario)`` of the episodes not yet in ``store``, built one at a time.

    A point whose axis values are each valid but not together (checked by building its
    scenario here) is recorded as an error without running.
    """
    for e in iter_episodes(spec):
        if e.id in store.records:
            continue
        running[e.id] = e
        try:
            scenario = build_scenario(spec, e)
        except SweepError as exc:
            on_record({"id": e.id, "metrics": None, "error": f"SweepError: {exc}",
                       "wall_time_s": 0.0})
            continue
        yield e.id, scenario


def run_sweep(
    spec: SweepSpec,
    out: str | Path,
    *,
    engine: str = "local",
    workers: int | None = None,
    address: str | None = None,
    force: bool = False,
    progress: bool = True,
) -> SweepOutcome:
    """Run the episodes of ``spec`` not yet in ``out``, then write results and summaries.

    Every value of every axis is validated (:func:`~freegait.sweep.grid.check_axes`) before
    anything runs or anything is written; each episode's scenario is then built just before
    it runs. Finished episodes are appended to ``out/episodes.jsonl`` as they end; the
    outputs are written from it once all are done. Running again resumes.

    Raises:
        SweepError / ConfigError: a bad sweep, a bad axis value, an option or a directory
            that belongs to another sweep (without ``force``).
        SweepInterruptedError: on Ctrl-C (the finished episodes are kept).
    """
    start = time.perf_counter()
    out = Path(out)
    workers = default_workers() if workers is None else workers
    runner = make_engine(engine, workers, address)
    check_axes(spec)
    total = spec.n_episodes
    with SweepStore(out) as store:
        store.adopt(spec, force=force)
        before = len(store.records)
        bar = progress_bar(total, f"sweep {spec.name}", "episode", initial=before,
                           enabled=progress)
        running: dict[str, Episode] = {}

        def on_record(record: dict[str, Any]) -> None:
            e = running.pop(record["id"])
            store.append({"id": e.id, "point": e.labels(spec.axes), **{
                k: v for k, v in record.items() if k != "id"}})
            bar.update(1)

        try:
            if before < total:
                runner.run(_tasks(spec, store, running, on_record), on_record)
        except KeyboardInterrupt:
            raise SweepInterruptedError(len(store.records), total, out) from None
        finally:
            bar.close()
        episodes = expand(spec)
        records = store.records
        files = _write_outputs(spec, store, episodes, records)
    summary = files.pop("__summary__")
    errors = sum(1 for e in episodes if records[e.id].get("error"))
    return SweepOutcome(out=out, total=total, ran=len(records) - before, errors=errors,
                        elapsed_s=time.perf_counter() - start, summary=summary,
                        files=files, engine=runner.describe())


def _write_outputs(
    spec: SweepSpec, store: SweepStore, episodes: list[Episode], records: Mapping[str, Any]
) -> dict[str, Any]:
    from freegait.sweep.plots import plot_summary

    header, rows = results_table(spec, episodes, records)
    files: dict[str, Any] = {RESULTS_FILE: store.write_csv(RESULTS_FILE, header, rows)}
    summary = summarize(spec, episodes, records)
    files["summary.json"] = store.write_text("summary.json", to_json(summary))
    files["summary.md"] = store.write_text("summary.md", summary_markdown(summary))
    for path in plot_summary(summary, store.dir):
        files[path.name] = path
    files["__summary__"] = summary
    return files
