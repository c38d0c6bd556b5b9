"""The benchmark episode and its timed loop (see :mod:`freegait.bench`).

The representative episode is the default hexapod on rough ground (2 cm) strewn with
forbidden cells (density 0.15), driven by sudden random command changes every 0.5-2 s
(:func:`random_commands`, a seeded :class:`numpy.random.Generator`). Each control tick of
the loop (the same loop as :func:`freegait.run.run_episode`: sense, control, act, step,
ground truth, log) is timed phase by phase with :func:`time.perf_counter_ns`; the whole
loop's CPU time is measured too, since a shared machine inflates wall times.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from freegait.episode import PHASES as STEPPER_PHASES

#: Phases of a control tick, timed separately: the stepper's, then logging.
PHASES = (*STEPPER_PHASES, "log")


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
    """Per-tick phase times [s] of one timed episode (arrays of shape (ticks,)).

    Attributes:
        phases: wall time of each phase in :data:`PHASES`, per tick.
        wall: wall time [s] of the whole loop; cpu: CPU time [s] of this process over it
            (what other work on a shared machine does not inflate).
        sim_time: simulated time [s]; ticks: control ticks; falls: falls in the episode.
        controls: (ticks, n_actuators) servo targets sent (MuJoCo; for the bare physics
            replay of the same run), or None.
        final_qpos: MuJoCo's generalised positions at the end (None for kinematic).
    """

    phases: dict[str, np.ndarray]
    wall: float
    cpu: float
    sim_time: float
    ticks: int
    falls: int
    controls: np.ndarray | None = None
    final_qpos: np.ndarray | None = None

    @property
    def total(self) -> np.ndarray:
        return sum(self.phases.values())  # type: ignore[return-value]


class _PhaseTimes:
    """A :data:`freegait.episode.PhaseClock` filling one column of phase times per tick."""

    def __init__(self, ticks: int) -> None:
        self.times = np.zeros((len(PHASES), ticks), dtype=np.int64)
        self.row = {p: i for i, p in enumerate(PHASES)}
        self.tick = 0
        self.last = time.perf_counter_ns()

    def __call__(self, phase: str) -> None:
        now = time.perf_counter_ns()
        self.times[self.row[phase], self.tick] = now - self.last
        self.last = now


def timed_episode(sim_kind: str, duration: float, seed: int = 0) -> TickTimes:
    """Run the representative episode with logging, timing each phase of every tick.

    The loop is :class:`freegait.episode.EpisodeStepper`'s (the one every episode runs),
    logged as :func:`freegait.run.run_episode` logs it.
    """
    from freegait.episode import EpisodeStepper
    from freegait.log import LogRecorder
    from freegait.run import _record
    from freegait.scenario import load_scenario

    scenario = load_scenario(representative_scenario_text(sim_kind, duration, seed))
    episode = EpisodeStepper(scenario)
    n = scenario.n_ticks
    ctrl = getattr(getattr(episode.sim, "data", None), "ctrl", None)
    controls = None if ctrl is None else np.zeros((n, len(ctrl)))
    recorder = LogRecorder()
    clock = _PhaseTimes(n)
    falls = 0
    was_fallen = False
    cpu0, start = time.process_time(), time.perf_counter_ns()
    clock.last = start
    for k in range(n):
        clock.tick = k
        tick = episode.step(clock=clock)
        _record(recorder, tick, episode.controller.stats, episode)
        clock("log")
        if controls is not None:
            controls[k] = ctrl
        falls += int(tick.truth.fallen and not was_fallen)
        was_fallen = bool(tick.truth.fallen)
    wall = (time.perf_counter_ns() - start) * 1e-9
    cpu = time.process_time() - cpu0
    phases = {p: clock.times[i] * 1e-9 for i, p in enumerate(PHASES)}
    qpos = getattr(getattr(episode.sim, "data", None), "qpos", None)
    return TickTimes(phases, wall, cpu, n * scenario.control_dt, n, falls, controls,
                     None if qpos is None else qpos.copy())


def bare_physics(duration: float, seed: int,
                 controls: np.ndarray) -> tuple[float, float, np.ndarray]:
    """Wall and CPU time [s] of the bare ``mj_step`` loop replaying ``controls``, and the
    final generalised positions (those of the timed run: the same run).

    The same model and initial state as the timed MuJoCo episode, each tick's servo targets
    set and ``control_dt / physics_dt`` steps taken, nothing else: what physics alone costs.
    """
    import mujoco

    from freegait.episode import EpisodeStepper
    from freegait.scenario import load_scenario

    scenario = load_scenario(representative_scenario_text("mujoco", duration, seed))
    sim: Any = EpisodeStepper(scenario).sim  # reset to the timed run's initial state
    model, data, sub = sim.model, sim.data, sim.n_substeps
    step = mujoco.mj_step
    cpu0, wall0 = time.process_time(), time.perf_counter()
    for row in controls:
        data.ctrl[:] = row
        for _ in range(sub):
            step(model, data)
    return time.perf_counter() - wall0, time.process_time() - cpu0, data.qpos.copy()


__all__ = [
    "PHASES",
    "TickTimes",
    "bare_physics",
    "random_commands",
    "representative_scenario_text",
    "timed_episode",
]
