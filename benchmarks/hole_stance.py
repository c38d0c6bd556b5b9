"""Forbidden cells in physics: success, falls, stalls, and the time feet stand in holes.

The default hexapod walks ``--duration`` seconds (15) over 5 cm forbidden cells on 2 cm
rough ground, terrain seeds 0..``--seeds``-1, straight ahead and with a 0.5 m turn to the
left at 5 s (the shape of ``benchmarks/study480.toml``), at each ``--densities`` value.
A run succeeds with no fall and no stall. Besides the rates, it prints the supporting
feet's time in holes (``hole_stance_s``, ``longest_hole_stance_s``: docs/mujoco.md, "Feet
that stand in holes"), which separates failing runs from the others more sharply than the
rates do. ``--set KEY=VALUE`` changes a ``[controller]`` setting (a TOML value), so that a
variant is compared on the same runs. ``--seen-footholds MARGIN`` lends the controller
perfect perception of the simulated terrain, clear of holes' edges by ``MARGIN`` [m]
(docs/mujoco.md, "Footholds seen"): what a robot that sees every hole would do::

    MUJOCO_GL=egl .venv/bin/python benchmarks/hole_stance.py [--densities 0.2] [--seeds 60]
    MUJOCO_GL=egl .venv/bin/python benchmarks/hole_stance.py --set speed=0.1
    MUJOCO_GL=egl .venv/bin/python benchmarks/hole_stance.py --seen-footholds 0.015
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from typing import Any

from cli_args import (
    at_least,
    check_controller,
    controller_setting,
    density,
    non_negative,
    positive,
)

from freegait.run import run_episode
from freegait.scenario import scenario_from_dict
from freegait.sim.seen_footholds import seeing

#: Command lists by name: straight, and a turn to the left at 5 s.
COMMANDS: dict[str, list[dict[str, float]]] = {
    "straight": [{"t": 0.0, "radius": float("inf")}],
    "turn": [{"t": 0.0, "radius": float("inf")}, {"t": 5.0, "radius": 0.5}],
}
#: A run "holds a foot in a hole" when one supporting foot stays in one this long [s].
LONG_HOLE_STANCE_S = 2.0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--densities", type=density, nargs="+", default=[0.2])
    p.add_argument("--seeds", type=at_least(1), default=60, help="terrain seeds 0..N-1")
    p.add_argument("--commands", choices=("both", *COMMANDS), default="both")
    p.add_argument("--duration", type=positive, default=15.0, help="[s] per run")
    p.add_argument("--sim", choices=("mujoco", "kinematic"), default="mujoco")
    p.add_argument("--workers", type=at_least(1), default=2)
    p.add_argument("--set", type=controller_setting, action="append", default=[],
                   metavar="KEY=VALUE", help="a [controller] setting (repeatable)")
    p.add_argument("--seen-footholds", type=non_negative, default=None, metavar="MARGIN",
                   help="footholds seen on the simulated terrain, MARGIN [m] from holes")
    return p


def scenario_dict(sim: str, cells_density: float, seed: int, commands: str, duration: float,
                  controller: dict[str, Any]) -> dict[str, Any]:
    """One run's scenario as parsed TOML."""
    return {
        "duration": duration, "sim": sim, "robot": {"model": "hexapod"},
        "terrain": {"kind": "forbidden_cells", "cell": 0.05, "density": cells_density,
                    "seed": seed, "base": {"kind": "rough", "amplitude": 0.02}},
        "controller": dict(controller),
        "commands": [dict(c) for c in COMMANDS[commands]],
    }


def _episode(job: tuple[str, float, int, str, float, dict[str, Any]],
             margin: float | None = None) -> dict[str, Any]:
    m = run_episode(scenario_from_dict(scenario_dict(*job)), progress=False,
                    setup=seeing(margin)).metrics
    return {k: m[k] for k in ("falls", "stalled", "displacement_m", "hole_stance_s",
                              "longest_hole_stance_s", "foothold_retries")}


def summary(runs: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Counts and hole-stance figures of one cell's runs."""
    ok = [not r["falls"] and not r["stalled"] for r in runs]
    held = [r["longest_hole_stance_s"] >= LONG_HOLE_STANCE_S for r in runs]
    pairs = list(zip(runs, ok, strict=True))

    def mean_of(picked: list[float]) -> float | None:
        return sum(picked) / len(picked) if picked else None

    return {
        "runs": len(runs),
        "succeed": sum(ok),
        "fell": sum(r["falls"] > 0 for r in runs),
        "stalled": sum(bool(r["stalled"]) for r in runs),
        "hole_stance_s": sum(r["hole_stance_s"] for r in runs),
        "hole_stance_ok_s": mean_of([r["hole_stance_s"] for r, g in pairs if g]),
        "hole_stance_failed_s": mean_of([r["hole_stance_s"] for r, g in pairs if not g]),
        "held_ok": sum(h and g for h, g in zip(held, ok, strict=True)),
        "held_failed": sum(h and not g for h, g in zip(held, ok, strict=True)),
        "mean_displacement_m": sum(r["displacement_m"] for r in runs) / len(runs),
        "refusals_per_run": sum(r["foothold_retries"] for r in runs) / len(runs),
    }


def _cell(value: float | None) -> str:
    return "-" if value is None else f"{value:.2f}"


def main() -> None:
    args = parser().parse_args()
    settings = dict(args.set)
    names = list(COMMANDS) if args.commands == "both" else [args.commands]
    cells = [(d, c) for d in args.densities for c in names]
    jobs = [(args.sim, d, s, c, args.duration, settings)
            for d, c in cells for s in range(args.seeds)]
    check_controller(parser(), settings)  # a bad --set: one line and exit 2, before any run
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(partial(_episode, margin=args.seen_footholds), jobs))
    seen = ("blind" if args.seen_footholds is None
            else f"footholds seen {args.seen_footholds:g} m clear of holes")
    print(f"{args.sim}, {args.duration:g} s, terrain seeds 0-{args.seeds - 1}, "
          f"controller settings {settings or 'default'}, {seen}\n")
    print("| density | command | succeed | with a fall | stalled | hole stance, all runs [s] "
          "| mean per succeeding / failing run [s] | runs with a foot 2 s in a hole, "
          "succeeding / failing | mean displacement [m] | refusals per run |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for i, (d, c) in enumerate(cells):
        s = summary(results[i * args.seeds:(i + 1) * args.seeds])
        print(f"| {d:g} | {c} | {s['succeed']} of {s['runs']} | {s['fell']} | {s['stalled']} "
              f"| {s['hole_stance_s']:.1f} | {_cell(s['hole_stance_ok_s'])} / "
              f"{_cell(s['hole_stance_failed_s'])} | {s['held_ok']} / {s['held_failed']} "
              f"| {s['mean_displacement_m']:.3f} | {s['refusals_per_run']:.1f} |")


if __name__ == "__main__":
    main()
