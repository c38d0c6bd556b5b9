"""Walking away from random initial stances: every built-in robot, flat and rough ground.

For each built-in robot and each ground (flat, and 2 cm rough), runs ``--n`` episodes of
``--duration`` seconds (6) straight ahead from the random initial stances with seeds
0..n-1 (scenario ``initial.feet = "random"``, docs/scenarios.md; the seed also sets the
rough ground's). A run passes when the body's net displacement (``displacement_m``, not
the path length) is at least ``--least`` [m] (0.3) and it does not fall. Prints one
Markdown row per robot and ground and then the failing seeds::

    MUJOCO_GL=egl .venv/bin/python benchmarks/random_stances.py --n 50 --sim mujoco
    .venv/bin/python benchmarks/random_stances.py --n 200 --sim kinematic --workers 2
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np
from cli_args import at_least, positive

from freegait.robot import BUILTIN_ROBOTS
from freegait.run import run_episode
from freegait.scenario import scenario_from_dict

#: Ground name -> scenario ``[terrain]`` table.
GROUNDS: dict[str, dict[str, Any]] = {
    "flat": {"kind": "flat"},
    "rough 2 cm": {"kind": "rough", "amplitude": 0.02},
}


def scenario_dict(sim: str, robot: str, ground: str, seed: int,
                  duration: float) -> dict[str, Any]:
    """One run's scenario as parsed TOML: straight ahead from the random stance ``seed``."""
    return {"duration": duration, "sim": sim, "seed": seed, "robot": {"model": robot},
            "terrain": dict(GROUNDS[ground]), "initial": {"feet": "random"},
            "commands": [{"t": 0.0, "radius": float("inf")}]}


def _episode(job: tuple[str, str, str, int, float]) -> dict[str, Any]:
    m = run_episode(scenario_from_dict(scenario_dict(*job)), progress=False).metrics
    return {k: m[k] for k in ("displacement_m", "falls", "stalled", "steps")}


def passes(metrics: dict[str, Any], least: float) -> bool:
    """Walked at least ``least`` [m] net and did not fall."""
    return bool(metrics["displacement_m"] >= least and metrics["falls"] == 0)


def cell_summary(runs: dict[int, dict[str, Any]], least: float) -> dict[str, Any]:
    """Runs, passes, falls, min and median displacement [m], failing seeds of one cell."""
    disp = np.array([m["displacement_m"] for m in runs.values()])
    return {"runs": len(runs), "passed": sum(passes(m, least) for m in runs.values()),
            "falls": sum(m["falls"] > 0 for m in runs.values()),
            "min_m": float(disp.min()), "median_m": float(np.median(disp)),
            "failing": sorted(s for s, m in runs.items() if not passes(m, least))}


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=at_least(1), default=50,
                   help="stances (seeds 0..N-1) per robot and ground")
    p.add_argument("--sim", choices=("mujoco", "kinematic"), default="kinematic")
    p.add_argument("--duration", type=positive, default=6.0, help="[s] per run")
    p.add_argument("--least", type=positive, default=0.3, help="[m] net displacement to pass")
    p.add_argument("--workers", type=at_least(1), default=2)
    p.add_argument("--robots", nargs="+", choices=sorted(BUILTIN_ROBOTS),
                   default=sorted(BUILTIN_ROBOTS), metavar="ROBOT",
                   help=f"built-in robots to run (default all: {' '.join(sorted(BUILTIN_ROBOTS))})")
    return p


def main() -> None:
    args = parser().parse_args()
    cells = [(r, g) for r in args.robots for g in GROUNDS]
    jobs = [(args.sim, r, g, s, args.duration) for r, g in cells for s in range(args.n)]
    with ProcessPoolExecutor(args.workers) as pool:
        got = dict(zip(jobs, pool.map(_episode, jobs, chunksize=4), strict=True))
    print("| robot | ground | runs | passed | falls | min displacement [m] |"
          " median displacement [m] |")
    print("|---|---|---|---|---|---|---|")
    sums = {}
    for r, g in cells:
        runs = {s: got[(args.sim, r, g, s, args.duration)] for s in range(args.n)}
        c = sums[(r, g)] = cell_summary(runs, args.least)
        print(f"| {r} | {g} | {c['runs']} | {c['passed']} | {c['falls']} | "
              f"{c['min_m']:.3f} | {c['median_m']:.3f} |")
    print()
    for (r, g), c in sums.items():
        if c["failing"]:
            print(f"failing, {r} on {g} (seed: displacement m, falls): " + ", ".join(
                f"{s}: {got[(args.sim, r, g, s, args.duration)]['displacement_m']:.3f}"
                f"{' fell' if got[(args.sim, r, g, s, args.duration)]['falls'] else ''}"
                for s in c["failing"]))
    passed = sum(c["passed"] for c in sums.values())
    total = sum(c["runs"] for c in sums.values())
    print(f"\n{passed} of {total} runs pass ({args.sim}, {args.duration:g} s, displacement"
          f" >= {args.least:g} m, no fall)")


if __name__ == "__main__":
    main()
