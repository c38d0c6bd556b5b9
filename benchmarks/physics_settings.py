"""Physics settings against speed and walking results: the table in docs/performance.md.

Runs a fixed set of MuJoCo episodes (hexapod, 2 cm rough ground with 5 cm forbidden cells
at density 0.15, terrain seeds 0..N-1, straight ahead then a sudden turn) once per setting
and prints one Markdown row per setting::

    MUJOCO_GL=egl .venv/bin/python benchmarks/physics_settings.py [--episodes 30] [--duration 6]

Speed is the physics-only real-time factor: simulated time over the CPU time spent in
``MujocoSimulator.step`` (CPU time, so that other work on a shared machine does not blur the
comparison, and only the physics, so that the controller's cost does not).
"""

from __future__ import annotations

import argparse
import functools
import json
import time
from typing import Any, ClassVar

import mujoco

from freegait.run import run_episode
from freegait.scenario import load_scenario
from freegait.sim import mujoco_sim

SCENARIO = """duration = {duration}
sim = "mujoco"
control_dt = {control_dt}
seed = {seed}
[terrain]
kind = "forbidden_cells"
cell = 0.05
density = 0.15
seed = {seed}
base = {{ kind = "rough", amplitude = 0.02, wavelength = 0.4, seed = {seed} }}
[mujoco]
region = [-1.0, 2.0, -1.5, 1.5]
physics_dt = {physics_dt}
hfield_resolution = {hfield}
[[commands]]
t = 0.0
radius = inf
[[commands]]
t = {turn}
radius = -0.5
"""

#: name -> (physics_dt [s], heightfield resolution [m], MjOption overrides)
SETTINGS: dict[str, tuple[float, float, dict[str, Any]]] = {
    "2 ms, Newton 50, elliptic, 1 cm (current)": (0.002, 0.01, {}),
    "4 ms, Newton 50, elliptic, 1 cm": (0.004, 0.01, {}),
    "5 ms, Newton 50, elliptic, 1 cm": (0.005, 0.01, {}),
    "2 ms, Newton 10, elliptic, 1 cm": (0.002, 0.01, {"iterations": 10, "ls_iterations": 10}),
    "2 ms, CG 50, elliptic, 1 cm": (0.002, 0.01, {"solver": mujoco.mjtSolver.mjSOL_CG}),
    "2 ms, Newton 50, pyramidal, 1 cm": (0.002, 0.01, {"cone": mujoco.mjtCone.mjCONE_PYRAMIDAL}),
    "2 ms, Newton 50, elliptic, 2 cm": (0.002, 0.02, {}),
    "4 ms, Newton 10, pyramidal, 2 cm": (
        0.004, 0.02, {"iterations": 10, "ls_iterations": 10,
                      "cone": mujoco.mjtCone.mjCONE_PYRAMIDAL}),
}


class _Clock:
    """Option overrides applied to every new simulator, and the time spent in its steps."""

    overrides: ClassVar[dict[str, Any]] = {}
    physics_s = 0.0


def _instrument() -> None:
    cls = mujoco_sim.MujocoSimulator
    init, step = cls.__init__, cls.step

    @functools.wraps(init)
    def timed_init(self: Any, *args: Any, **kwargs: Any) -> None:
        init(self, *args, **kwargs)
        for name, value in _Clock.overrides.items():
            setattr(self.model.opt, name, value)

    def timed_step(self: Any) -> None:
        t0 = time.process_time()
        step(self)
        _Clock.physics_s += time.process_time() - t0

    cls.__init__ = timed_init  # type: ignore[method-assign]
    cls.step = timed_step  # type: ignore[method-assign]


def run_setting(name: str, episodes: int, duration: float) -> dict[str, Any]:
    physics_dt, hfield, overrides = SETTINGS[name]
    _Clock.overrides, _Clock.physics_s = overrides, 0.0
    falls = successes = 0
    tracking: list[float] = []
    sim_time = 0.0
    for seed in range(episodes):
        # The control period must be a whole number of physics steps: 8 ms with 4 ms steps.
        control_dt = 0.008 if physics_dt == 0.004 else 0.01
        text = SCENARIO.format(duration=duration, seed=seed, physics_dt=physics_dt,
                               control_dt=control_dt,
                               hfield=hfield, turn=duration / 2)
        metrics = run_episode(load_scenario(text), progress=False).metrics
        falls += int(metrics["falls"] > 0)
        successes += int(metrics["falls"] == 0 and not metrics["stalled"])
        tracking.append(float(metrics["tracking_error_max_m"]))
        sim_time += float(metrics["sim_time_s"])
    tracking.sort()
    return {"setting": name, "episodes": episodes,
            "physics_rtf": sim_time / _Clock.physics_s,
            "episodes_with_falls": falls, "success": successes / episodes,
            "tracking_error_median_m": tracking[len(tracking) // 2],
            "tracking_error_max_m": tracking[-1]}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--episodes", type=int, default=30)
    parser.add_argument("--duration", type=float, default=6.0)
    parser.add_argument("--only", nargs="*", default=None)
    args = parser.parse_args()
    _instrument()
    print("| setting | physics x real time | episodes with falls | success | "
          "tracking error median / max [mm] |")
    print("|---|---|---|---|---|")
    for name in args.only or SETTINGS:
        r = run_setting(name, args.episodes, args.duration)
        print(f"| {name} | {r['physics_rtf']:.0f} | {r['episodes_with_falls']}/{r['episodes']} "
              f"| {r['success']:.2f} | {1e3 * r['tracking_error_median_m']:.0f} / "
              f"{1e3 * r['tracking_error_max_m']:.0f} |", flush=True)
        print("<!-- " + json.dumps(r) + " -->", flush=True)


if __name__ == "__main__":
    main()
