"""The sections of the results page made from single episodes and benchmarks."""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from freegait.results.studies import episode, episodes_data, scenario_data
from freegait.results.tables import _fmt, _table


def flat_ground_section() -> list[str]:
    straight = scenario_data(episodes_data()["flat_ground"])
    free = episode(straight)
    tripod = episode({**straight, "controller": {"gait": "tripod"}})
    log = free["log"]
    names = log.meta["leg_names"]
    settled = log.time >= 2.0
    sets = {
        frozenset(n for n, s in zip(names, row, strict=True) if not s)
        for row in log.stance[settled]
    }
    sets.discard(frozenset())
    xy = log.body_xyz[settled, :2]
    settled_speed = float(
        np.hypot(*(xy[-1] - xy[0])) / (log.time[settled][-1] - log.time[settled][0])
    )
    fm, tm = free["metrics"], tripod["metrics"]
    # The metric's own figure: the stroke over the swing's real duration (with the soft
    # touch-down, longer than the nominal swing time).
    theoretical = fm["tripod_speed_mps"]
    rows = [
        ["stroke (progress per support phase)", f"{log.meta['stroke']:.4f} m"],
        [
            "swing duration (nominal swing time)",
            f"{log.meta['swing_duration']:.3f} s ({log.meta['swing_time']:.2f} s)",
        ],
        ["theoretical tripod speed (stroke / swing duration)", f"{theoretical:.3f} m/s"],
        [
            "free gait: legs in the air together after 2 s",
            ", ".join("{" + " ".join(sorted(s)) + "}" for s in sorted(sets, key=sorted)),
        ],
        [
            "free gait: speed after 2 s",
            f"{settled_speed:.3f} m/s "
            f"(**{settled_speed / theoretical:.3f}** of the theoretical tripod speed)",
        ],
        [
            "free gait: mean speed over 12 s from the reference stance",
            f"{fm['mean_speed_mps']:.3f} m/s, duty factor {fm['duty_factor']:.3f}",
        ],
        [
            "periodic tripod: mean speed over 12 s",
            f"{tm['mean_speed_mps']:.3f} m/s, duty factor {tm['duty_factor']:.3f}",
        ],
        ["free / periodic tripod speed", f"**{fm['mean_speed_mps'] / tm['mean_speed_mps']:.3f}**"],
    ]
    return [
        "## Flat ground: the gait that emerges",
        "",
        "Default hexapod, kinematic simulator, straight ahead, no delay, starting from the",
        "reference stance. The swing's duration is its nominal time plus the soft touch-down's",
        "slower last 5 mm; a kinematic foot is sensed down at the first tick it reaches the",
        "ground, up to a tick early, so the free gait may walk a little faster than the ratio",
        "of stroke to duration.",
        "",
        *_table(["quantity", "value"], rows),
        "",
    ]


def stance_section(summary: Mapping[str, Any], work: Path) -> list[str]:
    rows = list(csv.DictReader((work / "stances" / "results.csv").open(encoding="utf-8")))
    falls = sum(int(float(r["falls"])) for r in rows)
    violations = sum(int(float(r["workspace_violations"])) for r in rows)
    dist = np.array([float(r["distance_m"]) for r in rows])
    ok = sum(1 for r in rows if r["success"] == "true" or r["success"] == "True")
    return [
        "## From random initial stances",
        "",
        f"{len(rows)} seeded random stances (each foot uniform in 90 % of its workspace "
        "disk), straight ahead, 4 s.",
        "",
        *_table(
            [
                "episodes",
                "walked 0.3 m",
                "falls",
                "workspace violations",
                "distance min / median [m]",
            ],
            [
                [
                    str(len(rows)),
                    str(ok),
                    str(falls),
                    str(violations),
                    f"{dist.min():.2f} / {np.median(dist):.2f}",
                ]
            ],
        ),
        "",
    ]


def mujoco_section() -> list[str]:
    rows = []
    for case in episodes_data()["mujoco"]:
        name = case["name"]
        mj = episode(scenario_data(case, sim="mujoco"))["metrics"]
        kin = episode(scenario_data(case, sim="kinematic"))["metrics"]
        rows.append(
            [
                name,
                _fmt(mj["mean_speed_mps"]),
                _fmt(kin["mean_speed_mps"]),
                _fmt(
                    mj["mean_speed_mps"] / kin["mean_speed_mps"] if kin["mean_speed_mps"] else None,
                    2,
                ),
                _fmt(1000 * mj["tracking_error_max_m"], 1),
                str(mj["falls"]),
                _fmt(1000 * mj["mean_stability_margin_m"], 1)
                if mj["mean_stability_margin_m"] is not None
                else "-",
                str(mj["no_support_ticks"]),
                str(mj["foothold_retries"]),
            ]
        )
    return [
        "## MuJoCo",
        "",
        "The same controller object driving the MuJoCo model through its joints, sensing the "
        "ground through touch sensors (docs/mujoco.md). 10 s episodes, default hexapod.",
        "",
        *_table(
            [
                "episode",
                "speed MuJoCo [m/s]",
                "speed kinematic [m/s]",
                "ratio",
                "tracking max [mm]",
                "falls",
                "mean static margin [mm]",
                "no-support ticks",
                "retries",
            ],
            rows,
        ),
        "",
        "No-support ticks are control ticks at which no touch sensor read over its threshold",
        "(feet bouncing at touch-down); the static margin is `-inf` there, so the table gives",
        "the mean over ticks with support instead of the minimum.",
        "",
    ]


def bench_section(quick: bool) -> list[str]:
    from freegait.bench import BenchConfig, format_results, run_benchmarks

    doc = run_benchmarks(BenchConfig.make(quick=quick))
    return [
        "## Benchmarks",
        "",
        "`freegait bench` on the machine below; timings vary with load, so compare ratios "
        "measured in one run.",
        "",
        "```",
        format_results(doc),
        "```",
        "",
    ]
