"""Path tracking on flat ground: crab angles and arcs, MuJoCo (or the kinematic simulator).

Runs the default hexapod for ``--duration`` seconds (10) on flat ground, once per command:
straight with crab angles 0, 0.3, ..., 3.0 rad, and arcs of radius 0.4 and 1.0 m with crab
0.5 rad. Prints one Markdown row per run with the metrics ``tracking_error_max_m`` (largest
distance from the commanded path) and ``heading_error_max_rad``, the mean speed, falls and
stall, and whether the run passes (tracking below ``--tracking`` [m] and heading below
``--heading`` [rad])::

    MUJOCO_GL=egl .venv/bin/python benchmarks/tracking.py [--sim mujoco] [--workers 2]
                                                          [--set KEY=VALUE ...]

``--set`` gives every run a ``[controller]`` setting (for example ``--set speed=0.1``, the
slow arcs of docs/mujoco.md, "Caution on today's controller, and arcs walked slowly").
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from cli_args import at_least, check_controller, controller_setting, positive

from freegait.run import run_episode
from freegait.scenario import scenario_from_dict

#: Straight crab angles [rad]: 0, 0.3, ..., 3.0.
CRABS = tuple(round(0.3 * k, 1) for k in range(11))
#: Arcs: (radius [m], crab [rad]).
ARCS = ((0.4, 0.5), (1.0, 0.5))
#: Ground the MuJoCo model covers [m]: 10 s at the default speed is about 3 m.
REGION = [-4.5, 4.5, -4.5, 4.5]


def cases() -> list[tuple[float, float]]:
    """Every run's command as (radius [m], crab [rad]); straight runs have radius inf."""
    return [(math.inf, crab) for crab in CRABS] + list(ARCS)


def scenario_dict(sim: str, radius: float, crab: float, duration: float,
                  controller: dict[str, Any] | None = None) -> dict[str, Any]:
    """One run's scenario, as parsed TOML: flat ground, reference stance, one command;
    ``controller`` is its ``[controller]`` table."""
    return {"duration": duration, "sim": sim, "mujoco": {"region": REGION},
            "controller": dict(controller or {}),
            "commands": [{"t": 0.0, "radius": radius, "crab": crab}]}


def _episode(job: tuple[str, float, float, float, dict[str, Any]]) -> dict[str, Any]:
    sim, radius, crab, duration, controller = job
    data = scenario_dict(sim, radius, crab, duration, controller)
    return run_episode(scenario_from_dict(data), progress=False).metrics


def passes(metrics: dict[str, Any], tracking: float, heading: float) -> bool:
    """Tracking error below ``tracking`` [m] and heading error below ``heading`` [rad]."""
    return bool(metrics["tracking_error_max_m"] < tracking
                and metrics["heading_error_max_rad"] < heading)


def _row(radius: float, crab: float, m: dict[str, Any], ok: bool) -> str:
    arc = "straight" if math.isinf(radius) else f"arc {radius:g} m"
    return (f"| {arc} | {crab:.1f} | {m['tracking_error_max_m'] * 1e3:.1f} | "
            f"{m['heading_error_max_rad']:.3f} | {m['mean_speed_mps']:.3f} | {m['falls']} | "
            f"{'yes' if m['stalled'] else 'no'} | {'yes' if ok else 'no'} |")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--sim", choices=("mujoco", "kinematic"), default="mujoco")
    p.add_argument("--duration", type=positive, default=10.0, help="[s] per run")
    p.add_argument("--workers", type=at_least(1), default=2)
    p.add_argument("--tracking", type=positive, default=0.03, help="[m] pass below")
    p.add_argument("--heading", type=positive, default=0.05, help="[rad] pass below")
    p.add_argument("--set", type=controller_setting, action="append", default=[],
                   metavar="KEY=VALUE", help="a [controller] setting for every run")
    return p


def main() -> None:
    p = parser()
    args = p.parse_args()
    settings = dict(args.set)
    check_controller(p, settings)
    jobs = [(args.sim, radius, crab, args.duration, settings) for radius, crab in cases()]
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(_episode, jobs))
    print("| command | crab [rad] | tracking max [mm] | heading max [rad] | mean speed [m/s] |"
          " falls | stalled | passes |")
    print("|---|---|---|---|---|---|---|---|")
    ok = [passes(m, args.tracking, args.heading) for m in results]
    for (_, radius, crab, _, _), m, good in zip(jobs, results, ok, strict=True):
        print(_row(radius, crab, m, good))
    given = "".join(f", {k} = {v!r}" for k, v in settings.items())
    print(f"\n{sum(ok)} of {len(ok)} runs pass ({args.sim}, {args.duration:g} s{given}: "
          f"tracking < {args.tracking * 1e3:g} mm and heading < {args.heading:g} rad)")


if __name__ == "__main__":
    main()
