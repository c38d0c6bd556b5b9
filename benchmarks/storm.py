"""A random command storm: minutes of sudden command changes over rough ground with holes.

The default hexapod walks ``--minutes`` simulated minutes (10) on 2 cm rough ground strewn
with 5 cm forbidden cells (density 0.15), driven by a new random command every 2-4 s
(:func:`storm_commands`: the benchmark episode's straight crabs, arcs, spot turns and twists
of :func:`freegait.bench_episode.random_commands`, a share of them replaced by stops; one
seeded :class:`numpy.random.Generator`). The same scenario runs on MuJoCo and on the
kinematic simulator; printed: falls, stall, longest swing, catches and aborts, each moving
segment's progress in MuJoCo over that on the kinematic simulator
(:func:`freegait.metrics.progress_ratios`), the wall time and the peak memory of the
process that ran the episode. ``--seen-footholds MARGIN`` lends the MuJoCo run perfect
perception of the terrain, ``MARGIN`` [m] clear of holes' edges (docs/mujoco.md, "Footholds
seen")::

    MUJOCO_GL=egl .venv/bin/python benchmarks/storm.py [--minutes 10] [--seed 0] [--workers 2]
                                                       [--set KEY=VALUE ...]

``--set`` gives both runs a ``[controller]`` setting (for example ``--set righting_tilt=0.2``).

The ground covers 20 m x 20 m (one period of the terrain's tiling): a storm is a random walk
and wanders several metres.
"""

from __future__ import annotations

import argparse
import resource
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
import tomlkit
from cli_args import at_least, check_controller, controller_setting, non_negative, positive

from freegait.bench_episode import random_commands
from freegait.metrics import progress_ratios
from freegait.run import run_episode
from freegait.scenario import scenario_from_dict
from freegait.sim.seen_footholds import seeing

#: Seconds between command changes.
INTERVAL_S = (2.0, 4.0)
#: Share of the commands that are stops.
STOP_SHARE = 0.15
#: Ground the MuJoCo model covers [m].
REGION = [-10.0, 10.0, -10.0, 10.0]
#: A moving segment counts as short of the kinematic progress below this ratio.
LEAST_RATIO = 0.6


def storm_commands(rng: np.random.Generator, duration: float) -> list[dict[str, Any]]:
    """Scenario ``[[commands]]`` tables: a new random command every 2-4 s over ``duration``
    [s], each a stop with probability :data:`STOP_SHARE`."""
    out = []
    for cmd in random_commands(rng, duration, INTERVAL_S):
        out.append({"t": cmd["t"], "stop": True} if rng.random() < STOP_SHARE else cmd)
    return out


def scenario_dict(sim: str, minutes: float, seed: int,
                  controller: dict[str, Any] | None = None) -> dict[str, Any]:
    """The storm's scenario as parsed TOML; the commands and the terrain come from ``seed``,
    ``controller`` is its ``[controller]`` table."""
    duration = 60.0 * minutes
    rough = {"kind": "rough", "amplitude": 0.02, "wavelength": 0.4, "seed": seed}
    return {
        "duration": duration, "sim": sim, "seed": seed, "controller": dict(controller or {}),
        "terrain": {"kind": "forbidden_cells", "cell": 0.05, "density": 0.15, "base": rough},
        "mujoco": {"region": REGION},
        "commands": storm_commands(np.random.default_rng(seed), duration),
    }


def _episode(job: tuple[str, float, int, str | None],
             margin: float | None = None,
             controller: dict[str, Any] | None = None) -> dict[str, Any]:
    sim, minutes, seed, out = job
    data = scenario_dict(sim, minutes, seed, controller)
    # With its text, the run's scenario.toml (--out) runs the same episode again.
    scenario = scenario_from_dict(data, source=tomlkit.dumps(data))
    out_dir = None if out is None else Path(out) / sim
    setup = seeing(margin) if sim == "mujoco" else None
    metrics = run_episode(scenario, progress=False, out_dir=out_dir, setup=setup).metrics
    peak_mib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return {**metrics, "peak_mib": peak_mib}


def ratio_summary(ratios: list[float | None], least: float = LEAST_RATIO) -> dict[str, Any]:
    """Moving segments compared, how many fall below ``least``, their minimum and median."""
    got = np.array([r for r in ratios if r is not None])
    if got.size == 0:
        return {"compared": 0, "short": 0, "min": None, "median": None}
    return {"compared": int(got.size), "short": int(np.sum(got < least)),
            "min": float(got.min()), "median": float(np.median(got))}


def _row(sim: str, m: dict[str, Any]) -> str:
    return (f"| {sim} | {m['sim_time_s']:.0f} | {m['falls']} | "
            f"{'yes' if m['stalled'] else 'no'} | {m['longest_stall_s']:.1f} | "
            f"{m['stall_time_s']:.1f} | {m['longest_swing_s']:.1f} | {m['catches']} | "
            f"{m['swing_aborts']} | {m['deadlock_escapes']} | {m['distance_m']:.1f} | "
            f"{m['wall_time_s']:.0f} | {m['peak_mib']:.0f} |")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--minutes", type=positive, default=10.0, help="simulated minutes")
    p.add_argument("--seed", type=at_least(0), default=0)
    p.add_argument("--workers", type=at_least(1), default=2)
    p.add_argument("--out", help="write each run's outputs (log, plots) to OUT/<sim>")
    p.add_argument("--seen-footholds", type=non_negative, default=None, metavar="MARGIN",
                   help="MuJoCo sees the footholds, MARGIN [m] from holes")
    p.add_argument("--set", type=controller_setting, action="append", default=[],
                   metavar="KEY=VALUE", help="a [controller] setting of both runs (repeatable)")
    return p


def main() -> None:
    p = parser()
    args = p.parse_args()
    check_controller(p, dict(args.set))
    sims = ("mujoco", "kinematic")
    with ProcessPoolExecutor(args.workers) as pool:
        jobs = [(s, args.minutes, args.seed, args.out) for s in sims]
        run = partial(_episode, margin=args.seen_footholds, controller=dict(args.set))
        got = dict(zip(sims, pool.map(run, jobs), strict=True))
    print("| sim | sim time [s] | falls | stalled | longest stall [s] | stall time [s] |"
          " longest swing [s] | catches | aborts | escapes | distance [m] | wall [s] |"
          " peak memory [MiB] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for sim in sims:
        print(_row(sim, got[sim]))
    ratios = progress_ratios(got["mujoco"], got["kinematic"])
    s = ratio_summary(ratios)
    short = [(i, r) for i, r in enumerate(ratios) if r is not None and r < LEAST_RATIO]
    if s["compared"]:
        print(f"\nprogress MuJoCo / kinematic over {s['compared']} moving segments: "
              f"min {s['min']:.2f}, median {s['median']:.2f}, {s['short']} below {LEAST_RATIO}")
    if short:
        print("short segments (index: ratio): "
              + ", ".join(f"{i}: {r:.2f}" for i, r in short))
    m = got["mujoco"]
    verdict = "passes" if m["falls"] == 0 and not m["stalled"] else "fails"
    print(f"\nstorm seed {args.seed}, {args.minutes:g} min: MuJoCo {verdict} "
          f"({m['falls']} falls, longest stall {m['longest_stall_s']:.1f} s)")


if __name__ == "__main__":
    main()
