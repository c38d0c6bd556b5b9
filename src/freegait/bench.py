"""Benchmarks: what the controller and the simulators cost, measured in one run.

``freegait bench [--json PATH] [--quick]`` runs every registered benchmark and prints (and
optionally writes as JSON) their figures together with the machine they ran on. Timings
are noisy, so every figure is a median, a spread (10-90 %), or a ratio of times measured in
the same run; nothing here asserts a speed.

The representative episode is the default hexapod on rough ground (2 cm) strewn with
forbidden cells (density 0.15), driven by sudden random command changes every 0.5-2 s
(:func:`random_commands`, a seeded :class:`numpy.random.Generator`). Each control tick of
the loop (the same loop as :func:`freegait.run.run_episode`: sense, control, act, step,
ground truth) is timed phase by phase with :func:`time.perf_counter_ns`.

Extension point: :data:`BENCHMARKS` maps a name to a function ``(BenchConfig) -> dict`` of
JSON-serialisable figures; decorate a function with :func:`register` to add one (a sweep
benchmark, episodes per second with 1 and all workers, goes there).
"""

from __future__ import annotations

import json
import math
import os
import platform
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from freegait.interface import Observation
from freegait.outputs import to_json, write_atomic

#: Phases of a control tick, timed separately.
PHASES = ("observe", "control", "apply", "step", "truth")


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


def random_commands(rng: np.random.Generator, duration: float,
                    interval: tuple[float, float] = (0.5, 2.0)) -> list[dict[str, Any]]:
    """Sudden command changes every ``interval`` seconds: straight with a random crab,
    arcs of either side, turns on the spot, and twists; as scenario ``[[commands]]`` tables."""
    out: list[dict[str, Any]] = []
    t = 0.0
    while t < duration:
        kind = int(rng.integers(4))
        if kind == 0:
            crab = float(rng.uniform(-math.pi, math.pi))
            cmd: dict[str, Any] = {"radius": math.inf, "crab": crab}
        elif kind == 1:
            side = 1.0 if rng.random() < 0.5 else -1.0
            cmd = {"radius": side * float(rng.uniform(0.3, 1.5)),
                   "crab": float(rng.uniform(-0.5, 0.5))}
        elif kind == 2:
            cmd = {"radius": 0.0 if rng.random() < 0.5 else -0.0}
        else:
            cmd = {"vx": float(rng.uniform(-0.2, 0.3)), "vy": float(rng.uniform(-0.2, 0.2)),
                   "wz": float(rng.uniform(-0.5, 0.5))}
        out.append({"t": round(t, 3), **cmd})
        t += float(rng.uniform(*interval))
    return out


def _toml_value(v: Any) -> str:
    if isinstance(v, float):
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        if v == 0.0 and math.copysign(1.0, v) < 0:
            return "-0.0"
        return repr(v)
    return repr(v)


def representative_scenario_text(sim: str, duration: float, seed: int = 0) -> str:
    """The benchmark episode as scenario TOML (see the module docstring)."""
    rng = np.random.default_rng(seed)
    lines = [
        f"duration = {duration!r}",
        f'sim = "{sim}"',
        f"seed = {seed}",
        "[terrain]",
        'kind = "forbidden_cells"',
        "cell = 0.05",
        "density = 0.15",
        f'base = {{ kind = "rough", amplitude = 0.02, wavelength = 0.4, seed = {seed} }}',
        "[mujoco]",
        "region = [-4.0, 4.0, -4.0, 4.0]",
        "[initial]",
        'feet = "random"',
    ]
    for cmd in random_commands(rng, duration):
        lines.append("[[commands]]")
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in cmd.items())
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class TickTimes:
    """Per-tick phase times [s] of one timed episode (arrays of shape (ticks,))."""

    phases: dict[str, np.ndarray]
    wall: float
    sim_time: float
    ticks: int
    falls: int

    @property
    def total(self) -> np.ndarray:
        return sum(self.phases.values())  # type: ignore[return-value]


def timed_episode(sim_kind: str, duration: float, seed: int = 0) -> TickTimes:
    """Run the representative episode, timing each phase of every tick."""
    from freegait.controller import FreeGaitController
    from freegait.run import make_simulator
    from freegait.scenario import load_scenario

    scenario = load_scenario(representative_scenario_text(sim_kind, duration, seed))
    robot = scenario.build_robot()
    terrain = scenario.build_terrain()
    sim = make_simulator(scenario, robot, terrain)
    controller = FreeGaitController(robot, scenario.controller)
    sim.reset(scenario.initial_feet(robot))
    controller.reset(sim.observe())
    schedule = scenario.schedule
    n = scenario.n_ticks
    times = {p: np.zeros(n) for p in PHASES}
    clock = time.perf_counter_ns
    falls = 0
    was_fallen = False
    start = clock()
    for k in range(n):
        t0 = clock()
        sensors = sim.observe()
        t1 = clock()
        command = schedule.commands[schedule.index_at(sensors.time)]
        action = controller.step(Observation(sensors, command))
        t2 = clock()
        sim.apply(action)
        t3 = clock()
        sim.step()
        t4 = clock()
        truth = sim.truth()
        t5 = clock()
        times["observe"][k] = t1 - t0
        times["control"][k] = t2 - t1
        times["apply"][k] = t3 - t2
        times["step"][k] = t4 - t3
        times["truth"][k] = t5 - t4
        falls += int(truth.fallen and not was_fallen)
        was_fallen = bool(truth.fallen)
    wall = (clock() - start) * 1e-9
    return TickTimes({p: v * 1e-9 for p, v in times.items()}, wall, n * scenario.control_dt,
                     n, falls)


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
        "ticks_per_s": ep.ticks / ep.wall,
        "real_time_factor": ep.sim_time / ep.wall,
        "controller_share": float(ep.phases["control"].sum() / ep.wall),
        "falls": ep.falls,
    }


@register("kinematic")
def bench_kinematic(cfg: BenchConfig) -> dict[str, Any]:
    """Whole-loop ticks per second of the kinematic simulator, and its own cost per tick."""
    ep = _episode("kinematic", cfg.kinematic_duration, cfg.seed)
    own = ep.phases["observe"] + ep.phases["apply"] + ep.phases["step"] + ep.phases["truth"]
    return {**_loop_figures(ep), "sim_cost_per_tick": _spread_us(own)}


@register("mujoco")
def bench_mujoco(cfg: BenchConfig) -> dict[str, Any]:
    """MuJoCo real-time factor without video, and the controller's share of the wall time."""
    import importlib.util

    if importlib.util.find_spec("mujoco") is None:
        return {"skipped": "mujoco is not installed"}
    ep = _episode("mujoco", cfg.mujoco_duration, cfg.seed)
    return {
        **_loop_figures(ep),
        "physics_share": float(ep.phases["step"].sum() / ep.wall),
        "step_cost_per_tick": _spread_us(ep.phases["step"]),
        "controller_cost_per_tick": _spread_us(ep.phases["control"]),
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


def run_benchmarks(cfg: BenchConfig, names: list[str] | None = None,
                   log: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Run the benchmarks (all registered, or ``names``) and return the JSON document."""
    results: dict[str, Any] = {}
    for name in names or list(BENCHMARKS):
        if log is not None:
            log(f"running {name} ...")
        results[name] = BENCHMARKS[name](cfg)
    _CACHE.clear()
    return {"quick": cfg.quick, "seed": cfg.seed, "machine": machine(),
            "benchmarks": results}


def format_results(doc: dict[str, Any]) -> str:
    """A readable summary of :func:`run_benchmarks`' document."""
    m = doc["machine"]
    b = doc["benchmarks"]
    lines = [f"machine: {m['cpu']}, {m['cores']} cores; python {m['python']}, numpy "
             f"{m['numpy']}, mujoco {m['mujoco']}" + (" (quick run)" if doc["quick"] else "")]
    if "controller" in b:
        c = b["controller"]
        lines.append(f"controller: {c['median_us']:.0f} us per tick (10-90 %: "
                     f"{c['p10_us']:.0f}-{c['p90_us']:.0f} us) over {c['ticks']} ticks")
    if "kinematic" in b:
        k = b["kinematic"]
        s = k["sim_cost_per_tick"]
        lines.append(f"kinematic simulator: {k['ticks_per_s']:.0f} ticks/s whole loop "
                     f"({k['real_time_factor']:.1f}x real time); simulator alone "
                     f"{s['median_us']:.0f} us per tick (10-90 %: {s['p10_us']:.0f}-"
                     f"{s['p90_us']:.0f} us); controller {100 * k['controller_share']:.0f} % "
                     "of the wall time")
    if "mujoco" in b:
        j = b["mujoco"]
        if "skipped" in j:
            lines.append(f"mujoco: skipped ({j['skipped']})")
        else:
            lines.append(f"mujoco (no video): {j['real_time_factor']:.1f}x real time "
                         f"({j['ticks_per_s']:.0f} ticks/s); controller "
                         f"{100 * j['controller_share']:.0f} %, physics "
                         f"{100 * j['physics_share']:.0f} % of the wall time")
    if "sweep" in b:
        w = b["sweep"]
        lines.append(f"sweep: {w['episodes_per_s_1_worker']:.2f} episodes/s with 1 worker, "
                     f"{w['episodes_per_s_all_workers']:.2f} with {w['workers']} "
                     f"(x{w['speedup']:.2f}); {w['episodes']} episodes of "
                     f"{w['episode_duration_s']:g} s")
    for name, value in b.items():
        if name not in ("controller", "kinematic", "mujoco", "sweep"):
            lines.append(f"{name}: {json.dumps(value)}")
    return "\n".join(lines)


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
    "bench_command",
    "format_results",
    "machine",
    "random_commands",
    "register",
    "representative_scenario_text",
    "run_benchmarks",
    "timed_episode",
]
