"""``freegait results``: regenerate docs/results.md from sweeps, episodes and benchmarks.

Every figure in the page comes from a run of this command on the committed code. The
studies are data (sweep files and episode tables in ``freegait/data/studies/``, see
:mod:`freegait.results.studies`); the sweeps are kept in a work directory and are
resumable, like any sweep: stopping the command and starting it again finishes only what
is missing.
"""

from __future__ import annotations

import datetime as _dt
from collections.abc import Callable
from pathlib import Path

from freegait.outputs import write_atomic
from freegait.results.config import DELAYS, DENSITIES, GAITS, SIMS, ResultsConfig
from freegait.results.sections import (
    bench_section,
    flat_ground_section,
    mujoco_section,
    stance_section,
)
from freegait.results.studies import (
    STUDIES,
    episode,
    log,
    run_study,
    study_data,
    study_spec,
)
from freegait.results.study_sections import (
    _claim,
    balance_section,
    delay_section,
    gait_section,
    memory_section,
    transition_section,
)
from freegait.results.tables import _cell, _median, _num, _rate

__all__ = [
    "DELAYS",
    "DENSITIES",
    "GAITS",
    "SIMS",
    "STUDIES",
    "ResultsConfig",
    "_cell",
    "_claim",
    "_median",
    "_num",
    "_rate",
    "study_data",
    "study_spec",
    "write_results",
]


def flat_speeds(cfg: ResultsConfig) -> dict[str, float]:
    """Mean speed [m/s] of the free gait walking straight on flat ground for
    ``cfg.duration``, per simulator: the reference of the foothold-memory study."""
    sims = SIMS if cfg.mujoco else ("kinematic",)
    return {
        sim: float(episode({"duration": cfg.duration, "sim": sim,
                            "commands": [{"t": 0.0, "radius": float("inf")}]})
                   ["metrics"]["mean_speed_mps"])
        for sim in sims
    }


def write_results(
    out: str | Path, work: str | Path, cfg: ResultsConfig, progress: bool = True
) -> Path:
    """Run everything and write the results page atomically to ``out``."""
    from freegait.bench import machine

    out, work = Path(out), Path(work)
    work.mkdir(parents=True, exist_ok=True)

    def study(name: str) -> dict[str, object]:
        return run_study(name, work, cfg, progress)

    steps: list[tuple[str, Callable[[], list[str]]]] = [
        ("flat ground", flat_ground_section),
        ("random stances", lambda: stance_section(study("stances"), work)),
        ("transitions", lambda: transition_section(study("transitions"))),
        ("gaits", lambda: gait_section(study("gaits"), cfg)),
        ("memory", lambda: memory_section(study("memory"), flat_speeds(cfg))),
        ("balance", lambda: balance_section(study("balance"))),
        ("delay", lambda: delay_section(study("delay"))),
    ]
    if cfg.mujoco:
        steps.append(("mujoco", mujoco_section))
    steps.append(("benchmarks", lambda: bench_section(quick=cfg.seeds < 30)))
    m = machine()
    lines = [
        "# Results",
        "",
        "Regenerate this page with `make results` (`freegait results --out docs/results.md`). "
        f"Written {_dt.date.today().isoformat()} on {m['cpu']}, {m['cores']} cores, "
        f"Python {m['python']}, numpy {m['numpy']}, mujoco {m['mujoco']}.",
        "",
    ]
    for name, section in steps:
        log(f"{name} ...")
        lines += section()
    out.parent.mkdir(parents=True, exist_ok=True)
    return write_atomic(out, "\n".join(lines) + "\n")
