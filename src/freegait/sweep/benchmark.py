"""The sweep benchmark: episodes per second with one worker and with all of them.

Added to :data:`freegait.bench.BENCHMARKS` as ``"sweep"`` by an explicit call of
:func:`register_sweep_benchmark` (the ``freegait bench`` and ``freegait results`` commands
make it).
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

from freegait.bench import BENCHMARKS, BenchConfig
from freegait.sweep.engines import default_workers

_SWEEP = """name = "bench"
[base]
duration = {duration}
[base.terrain]
kind = "forbidden_cells"
density = 0.2
[[base.commands]]
t = 0.0
radius = inf
[axes]
"terrain.seed" = {{ range = {episodes} }}
"""


def _rate(workers: int, episodes: int, duration: float) -> float:
    from freegait.sweep import run_sweep
    from freegait.sweep.spec import load_sweep

    spec = load_sweep(_SWEEP.format(duration=duration, episodes=episodes))
    with tempfile.TemporaryDirectory() as tmp:
        outcome = run_sweep(spec, Path(tmp) / "sweep", workers=workers, progress=False)
    return outcome.total / outcome.elapsed_s


def bench_sweep(cfg: BenchConfig) -> dict[str, Any]:
    """Episodes per second of a small sweep (kinematic, forbidden cells), 1 and all workers."""
    episodes, duration = (8, 1.0) if cfg.quick else (40, 4.0)
    workers = default_workers()
    one = _rate(1, episodes, duration)
    many = _rate(workers, episodes, duration)
    return {
        "episodes": episodes,
        "episode_duration_s": duration,
        "workers": workers,
        "episodes_per_s_1_worker": one,
        "episodes_per_s_all_workers": many,
        "speedup": many / one,
    }


def register_sweep_benchmark() -> None:
    """Add :func:`bench_sweep` to the benchmarks, as ``"sweep"``, after the built-in ones."""
    BENCHMARKS.setdefault("sweep", bench_sweep)
