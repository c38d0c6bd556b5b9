"""Benchmarks: what the controller and the simulators cost, measured in one run.

``freegait bench [--json PATH] [--quick]`` runs every registered benchmark and prints (and
optionally writes as JSON) their figures together with the machine they ran on. Timings
are noisy, so every figure is a median, a spread (10-90 %), or a ratio of times measured in
the same run; nothing here asserts a speed.

The representative episode and its timed loop are in :mod:`freegait.bench_episode`; the
rendering and memory benchmarks in :mod:`freegait.bench_render` and
:mod:`freegait.bench_memory`. The figures compared across versions are also written flat at
the top of the JSON document (:func:`headline`). Figures are wall-clock unless named
``cpu``; on a machine shared with other work the CPU-time figures are the steadier ones.

Extension point: :data:`BENCHMARKS` maps a name to a function ``(BenchConfig) -> dict`` of
JSON-serialisable figures; decorate a function with :func:`register` to add one (a sweep
benchmark, episodes per second with 1 and all workers, goes there).
"""

from __future__ import annotations

import json
import os
import platform
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from freegait.bench_episode import (
    PHASES,
    TickTimes,
    bare_physics,
    random_commands,
    representative_scenario_text,
    timed_episode,
)
from freegait.outputs import to_json, write_atomic


@dataclass(frozen=True)
class BenchConfig:
    """What the benchmarks run.

    Attributes:
        quick: short episodes (for tests and a first look); figures are noisier.
        seed: seed of the terrain and of the random commands.
        kinematic_duration: simulated time [s] of the kinematic episode.
        mujoco_duration: simulated time [s] of the MuJoCo episode.
    """

    quick: bool = False
    seed: int = 0
    kinematic_duration: float = 60.0
    mujoco_duration: float = 20.0

    @classmethod
    def make(cls, quick: bool = False, seed: int = 0) -> BenchConfig:
        if quick:
            return cls(quick=True, seed=seed, kinematic_duration=3.0, mujoco_duration=1.5)
        return cls(quick=False, seed=seed)


BenchFunction = Callable[[BenchConfig], dict[str, Any]]
#: The registered benchmarks, run in this order by :func:`run_benchmarks`.
BENCHMARKS: dict[str, BenchFunction] = {}


def register(name: str) -> Callable[[BenchFunction], BenchFunction]:
    """Decorator: add a benchmark ``(BenchConfig) -> dict`` under ``name``."""

    def wrap(fn: BenchFunction) -> BenchFunction:
        BENCHMARKS[name] = fn
        return fn

    return wrap


def _spread_us(x: np.ndarray) -> dict[str, float]:
    p10, p50, p90 = np.percentile(x, [10, 50, 90])
    return {"median_us": float(p50 * 1e6), "p10_us": float(p10 * 1e6),
            "p90_us": float(p90 * 1e6)}


_CACHE: dict[tuple[str, float, int], TickTimes] = {}


def _episode(sim_kind: str, duration: float, seed: int) -> TickTimes:
    key = (sim_kind, duration, seed)
    if key not in _CACHE:
        _CACHE[key] = timed_episode(sim_kind, duration, seed)
    return _CACHE[key]


@register("controller")
def bench_controller(cfg: BenchConfig) -> dict[str, Any]:
    """Controller cost per tick over the representative kinematic episode."""
    ep = _episode("kinematic", cfg.kinematic_duration, cfg.seed)
    return {"episode": "kinematic, hexapod, rough + forbidden cells, random commands",
            "ticks": ep.ticks, **_spread_us(ep.phases["control"])}


def _loop_figures(ep: TickTimes) -> dict[str, Any]:
    """The figures every simulator's loop reports: rates, real-time factor, controller share."""
    return {
        "ticks": ep.ticks,
        "sim_time_s": ep.sim_time,
        "wall_time_s": ep.wall,
        "cpu_time_s": ep.cpu,
        "ticks_per_s": ep.ticks / ep.wall,
        "ticks_per_cpu_s": ep.ticks / ep.cpu,
        "real_time_factor": ep.sim_time / ep.wall,
        "controller_share": float(ep.phases["control"].sum() / ep.wall),
        "log_share": float(ep.phases["log"].sum() / ep.wall),
        "falls": ep.falls,
    }


@register("kinematic")
def bench_kinematic(cfg: BenchConfig) -> dict[str, Any]:
    """Whole-loop ticks per second of the kinematic simulator, and its own cost per tick."""
    ep = _episode("kinematic", cfg.kinematic_duration, cfg.seed)
    own = ep.phases["observe"] + ep.phases["apply"] + ep.phases["step"] + ep.phases["truth"]
    return {**_loop_figures(ep), "sim_cost_per_tick": _spread_us(own),
            "log_cost_per_tick": _spread_us(ep.phases["log"])}


@register("mujoco")
def bench_mujoco(cfg: BenchConfig) -> dict[str, Any]:
    """MuJoCo real-time factor without video, the controller's share of the wall time, and
    the bare physics loop of the same model replaying the same run's servo targets."""
    import importlib.util

    if importlib.util.find_spec("mujoco") is None:
        return {"skipped": "mujoco is not installed"}
    ep = _episode("mujoco", cfg.mujoco_duration, cfg.seed)
    assert ep.controls is not None
    bare_wall, bare_cpu, _ = bare_physics(cfg.mujoco_duration, cfg.seed, ep.controls)
    return {
        **_loop_figures(ep),
        "physics_share": float(ep.phases["step"].sum() / ep.wall),
        "step_cost_per_tick": _spread_us(ep.phases["step"]),
        "controller_cost_per_tick": _spread_us(ep.phases["control"]),
        "simulator_cost_per_tick": _spread_us(
            ep.phases["observe"] + ep.phases["apply"] + ep.phases["truth"]),
        "physics_only_wall_time_s": bare_wall,
        "physics_only_real_time_factor": ep.sim_time / bare_wall,
        "loop_over_physics": bare_wall / ep.wall,
        "loop_over_physics_cpu": bare_cpu / ep.cpu,
    }


def machine() -> dict[str, Any]:
    """The machine the figures were measured on."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    versions: dict[str, Any] = {"python": platform.python_version(), "numpy": np.__version__}
    try:
        import mujoco

        versions["mujoco"] = mujoco.__version__
    except ImportError:
        versions["mujoco"] = None
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count() or 1
    return {"cpu": cpu, "cores": cores, "platform": platform.platform(), **versions}


def _register_siblings() -> None:
    """The benchmarks that live in their own modules, registered explicitly."""
    from freegait.bench_memory import bench_memory
    from freegait.bench_render import bench_render

    BENCHMARKS.setdefault("render", bench_render)
    BENCHMARKS.setdefault("memory", bench_memory)


def headline(results: dict[str, Any]) -> dict[str, Any]:
    """The figures compared across versions, flat (None where a benchmark did not run)."""

    def get(name: str, *path: str) -> Any:
        value: Any = results.get(name)
        for key in path:
            if not isinstance(value, dict) or key not in value:
                return None
            value = value[key]
        return value

    sweep_workers = get("sweep", "workers")
    return {
        "controller_us_median": get("controller", "median_us"),
        "kinematic_ticks_per_s": get("kinematic", "ticks_per_s"),
        "kinematic_sim_us_median": get("kinematic", "sim_cost_per_tick", "median_us"),
        "mujoco_real_time_factor": get("mujoco", "real_time_factor"),
        "mujoco_physics_only_real_time_factor": get("mujoco", "physics_only_real_time_factor"),
        "mujoco_loop_over_physics": get("mujoco", "loop_over_physics"),
        "render_fps": get("render", "frames_per_s"),
        "sweep_speedup_2_workers": get("sweep", "speedup") if sweep_workers == 2 else None,
        "log_bytes_per_sim_min": get("memory", "log_file_bytes_per_min"),
        "peak_memory_bytes_per_sim_min": get("memory", "peak_memory_bytes_per_min"),
        "compile_time_s": 0.0,  # nothing is compiled at run time (no JIT)
    }


def run_benchmarks(cfg: BenchConfig, names: list[str] | None = None,
                   log: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Run the benchmarks (all registered, or ``names``) and return the JSON document.

    The document's top level holds :func:`headline`'s figures beside the machine and the
    full results; wall-clock figures include whatever else the machine was doing (the CPU
    time of the loops is reported beside them).
    """
    _register_siblings()
    results: dict[str, Any] = {}
    for name in names or list(BENCHMARKS):
        if log is not None:
            log(f"running {name} ...")
        results[name] = BENCHMARKS[name](cfg)
    _CACHE.clear()
    return {"quick": cfg.quick, "seed": cfg.seed, **headline(results), "machine": machine(),
            "benchmarks": results}


def format_results(doc: dict[str, Any]) -> str:
    """A readable summary of :func:`run_benchmarks`' document."""
    m = doc["machine"]
    b = doc["benchmarks"]
    lines = [f"machine: {m['cpu']}, {m['cores']} cores; python {m['python']}, numpy "
             f"{m['numpy']}, mujoco {m['mujoco']}" + (" (quick run)" if doc["quick"] else "")]
    for name, describe in _SUMMARIES.items():
        if name in b:
            lines.extend(describe(b[name]))
    for name, value in b.items():
        if name not in _SUMMARIES:
            lines.append(f"{name}: {json.dumps(value)}")
    return "\n".join(lines)


def _spread(t: dict[str, Any]) -> str:
    """``"<median> us per tick (10-90 %: <p10>-<p90> us)"`` of a :class:`TickTimes` summary."""
    return (f"{t['median_us']:.0f} us per tick (10-90 %: {t['p10_us']:.0f}-{t['p90_us']:.0f} "
            "us)")


def _controller_summary(c: dict[str, Any]) -> list[str]:
    return [f"controller: {_spread(c)} over {c['ticks']} ticks"]


def _kinematic_summary(k: dict[str, Any]) -> list[str]:
    loop = f"{k['ticks_per_s']:.0f} ticks/s whole loop ({k['real_time_factor']:.1f}x real time)"
    share = f"controller {100 * k['controller_share']:.0f} % of the wall time"
    return [f"kinematic simulator: {loop}; simulator alone {_spread(k['sim_cost_per_tick'])}; "
            f"{share}"]


def _mujoco_summary(j: dict[str, Any]) -> list[str]:
    if "skipped" in j:
        lines = [f"mujoco: skipped ({j['skipped']})"]
    else:
        shares = (f"controller {100 * j['controller_share']:.0f} %, physics "
                  f"{100 * j['physics_share']:.0f} % of the wall time")
        lines = [f"mujoco (no video): {j['real_time_factor']:.1f}x real time "
                 f"({j['ticks_per_s']:.0f} ticks/s); {shares}"]
    if "physics_only_real_time_factor" in j:
        ratios = (f"whole loop / physics {j['loop_over_physics']:.2f} (CPU time: "
                  f"{j['loop_over_physics_cpu']:.2f})")
        lines.append("mujoco bare physics, same model and run: "
                     f"{j['physics_only_real_time_factor']:.1f}x real time; {ratios}")
    return lines


def _render_summary(r: dict[str, Any]) -> list[str]:
    if "frames_per_s" not in r:
        return []
    return [f"render: {r['frames_per_s']:.1f} frames/s at {r['width']}x{r['height']} "
            f"with overlays, encoding included ({r['frames']} frames)"]


def _memory_summary(mem: dict[str, Any]) -> list[str]:
    disk = f"log {mem['log_file_bytes_per_min'] / 1e6:.2f} MB per simulated minute on disk"
    peak = f"peak memory +{mem['peak_memory_bytes_per_min'] / 1e6:.1f} MB per simulated minute"
    hour = f"a 1-hour kinematic episode ~{mem['one_hour_peak_estimate_bytes'] / 1e9:.2f} GB peak"
    return [f"memory: {disk}, {peak}; {hour}"]


def _sweep_summary(w: dict[str, Any]) -> list[str]:
    rates = (f"{w['episodes_per_s_1_worker']:.2f} episodes/s with 1 worker, "
             f"{w['episodes_per_s_all_workers']:.2f} with {w['workers']} (x{w['speedup']:.2f})")
    return [f"sweep: {rates}; {w['episodes']} episodes of {w['episode_duration_s']:g} s"]


#: The summary lines of each benchmark's figures, in the order they are printed.
_SUMMARIES: dict[str, Callable[[dict[str, Any]], list[str]]] = {
    "controller": _controller_summary,
    "kinematic": _kinematic_summary,
    "mujoco": _mujoco_summary,
    "render": _render_summary,
    "memory": _memory_summary,
    "sweep": _sweep_summary,
}


def bench_command(json_path: str | None, quick: bool, quiet: bool = False) -> int:
    """``freegait bench``: run, print, and optionally write the JSON document."""
    log = None if quiet else (lambda msg: print(f"freegait: bench: {msg}", file=sys.stderr))
    doc = run_benchmarks(BenchConfig.make(quick=quick), log=log)
    print(format_results(doc))
    if json_path is not None:
        path = Path(json_path)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, to_json(doc))
    return 0


__all__ = [
    "BENCHMARKS",
    "PHASES",
    "BenchConfig",
    "TickTimes",
    "bare_physics",
    "bench_command",
    "format_results",
    "headline",
    "machine",
    "random_commands",
    "register",
    "representative_scenario_text",
    "run_benchmarks",
    "timed_episode",
]
