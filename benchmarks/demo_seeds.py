"""The demo re-seeded: MuJoCo against the kinematic simulator, segment by segment.

Runs the built-in demo (``freegait demo``'s scenario) with each seed on both simulators and
prints one Markdown row per seed: falls, the longest stall, and for every moving command
segment the progress MuJoCo achieved over the progress the kinematic simulator achieved on
the same scenario (progress: planar displacement plus the characteristic length times the
yaw change, as in ``metrics.json``'s ``segments``). A seed passes with no fall, no stall and
every ratio at least ``--ratio``::

    MUJOCO_GL=egl .venv/bin/python benchmarks/demo_seeds.py [--seeds 1-20] [--workers 2]

The seed replaces the scenario's top-level seed: the forbidden cells' layout and the random
initial stance (the rough base keeps its own seed). ``--seen-footholds MARGIN`` lends the
MuJoCo runs perfect perception of the terrain, ``MARGIN`` [m] clear of holes' edges
(docs/mujoco.md, "Footholds seen"); the kinematic reference stays blind.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from functools import partial
from typing import Any

from cli_args import check_controller, controller_setting, non_negative, seed_list

from freegait.run import run_episode
from freegait.scenario import demo_scenario_text, load_scenario
from freegait.sim.seen_footholds import seeing


def _episode(job: tuple[str, int], margin: float | None = None,
             controller: dict[str, Any] | None = None) -> dict[str, Any]:
    sim, seed = job
    text = demo_scenario_text().replace('sim = "kinematic"', f'sim = "{sim}"')
    text = text.replace("seed = 7", f"seed = {seed}", 1)
    scenario = load_scenario(text)
    if controller:
        scenario = replace(scenario, controller=replace(scenario.controller, **controller))
    setup = seeing(margin) if sim == "mujoco" else None
    return run_episode(scenario, progress=False, setup=setup).metrics


def _row(seed: int, mujoco: dict[str, Any], kinematic: dict[str, Any], least: float) -> str:
    ratios = [
        m["achieved_progress_m"] / max(k["achieved_progress_m"], 1e-9)
        for m, k in zip(mujoco["segments"], kinematic["segments"], strict=True)
        if k["asked_progress_m"] > 0
    ]
    ok = mujoco["falls"] == 0 and not mujoco["stalled"] and min(ratios) >= least
    cells = " | ".join(f"{r:.2f}" for r in ratios)
    return (f"| {seed} | {'yes' if ok else 'no'} | {mujoco['falls']} | "
            f"{mujoco['longest_stall_s']:.1f} | {cells} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=seed_list, default="1-20",
                        help="seeds and ranges, e.g. 1-20 or 12,55,60-62")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--ratio", type=float, default=0.6)
    parser.add_argument("--seen-footholds", type=non_negative, default=None, metavar="MARGIN",
                        help="MuJoCo sees the footholds, MARGIN [m] from holes")
    parser.add_argument("--set", type=controller_setting, action="append", default=[],
                        metavar="KEY=VALUE", help="a [controller] setting of both runs "
                        "(repeatable)")
    args = parser.parse_args()
    check_controller(parser, dict(args.set))
    seeds = args.seeds
    jobs = [(sim, seed) for seed in seeds for sim in ("kinematic", "mujoco")]
    run = partial(_episode, margin=args.seen_footholds, controller=dict(args.set))
    with ProcessPoolExecutor(args.workers) as pool:
        metrics = dict(zip(jobs, pool.map(run, jobs), strict=True))
    print("| seed | passes | falls | longest stall [s] |"
          " progress MuJoCo / kinematic per moving segment |")
    print("|---|---|---|---|---|")
    rows = [_row(s, metrics[("mujoco", s)], metrics[("kinematic", s)], args.ratio) for s in seeds]
    print("\n".join(rows))
    passed = sum("| yes |" in row for row in rows)
    fell = sum(metrics[("mujoco", s)]["falls"] > 0 for s in seeds)
    stalled = sum(bool(metrics[("mujoco", s)]["stalled"]) for s in seeds)
    print(f"\n{passed} of {len(seeds)} seeds pass; {fell} with a fall, {stalled} with a stall")


if __name__ == "__main__":
    main()
