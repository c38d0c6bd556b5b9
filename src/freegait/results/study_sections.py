"""The sections of the results page made from the sweeps' summaries."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from freegait.results.config import DELAYS, DENSITIES, GAITS, ResultsConfig
from freegait.results.tables import _cell, _median, _num, _rate, _table


def gait_section(summary: Mapping[str, Any], cfg: ResultsConfig) -> list[str]:
    lines = [
        "## Free gait against periodic gaits on forbidden cells",
        "",
        f"Hexapod on 4 cm forbidden cells, {cfg.seeds} terrains per density, {cfg.duration:g} s "
        "episodes, straight ahead or a sudden 0.5 m-radius left turn at 3 s. Success: no fall, "
        "not stalled, and at least 0.5 m travelled. Success rates with Wilson 95 % intervals; "
        "medians with bootstrap 95 % intervals. The periodic gaits share the free gait's AEPs, "
        "foothold search, swing and balance; only the gait pattern differs (docs/controller.md). "
        "A fixed pattern lifts the next legs on schedule even while a foot is still searching "
        "for ground, or after a sudden command change has lengthened the swings, and then the "
        "robot tips; the wave gait, one leg at a time, tips least but is slow.",
        "",
    ]
    for command in ("straight", "turn"):
        lines += _gait_tables(summary, command)
    return lines


def _gait_cell(summary: Mapping[str, Any], gait: str, density: float,
               command: str) -> Mapping[str, Any]:
    return _cell(summary, **{"controller.gait": gait, "terrain.density": _num(density),
                             "commands": command})


def _gait_tables(summary: Mapping[str, Any], command: str) -> list[str]:
    """Success rates, the claim checked, and medians of one command of the gait study."""
    lines = [f"### Success rate, {command}", ""]
    rows = [[f"{d:g}", *(_rate(_gait_cell(summary, g, d, command)) for g in GAITS)]
            for d in DENSITIES]
    lines += [*_table(["density", *GAITS], rows), ""]
    lines += [*_claim(summary, command), ""]
    lines += [f"### Median speed [m/s] and stability margins [mm], {command}", ""]
    rows = []
    for d in DENSITIES:
        for g in GAITS:
            c = _gait_cell(summary, g, d, command)
            rows.append([
                f"{d:g}",
                g,
                _median(c, "mean_speed_mps"),
                _median(c, "min_stability_margin_m", 1000, 1),
                _median(c, "longitudinal_margin_min_m", 1000, 1),
                _median(c, "energy_margin_min_m", 1000, 1),
                _median(c, "duty_factor", 1, 2),
            ])
    header = ["density", "gait", "speed", "static margin min", "longitudinal min",
              "energy min", "duty factor"]
    return [*_table(header, rows), ""]


def _claim(summary: Mapping[str, Any], command: str) -> list[str]:
    """The paper's claim checked on the table: free beats every periodic gait from 0.2 up."""
    worse = []
    for d in DENSITIES:
        if d < 0.2:
            continue
        free = _cell(
            summary, **{"controller.gait": "free", "terrain.density": _num(d), "commands": command}
        )["success_rate"]
        for g in GAITS[1:]:
            other = _cell(
                summary, **{"controller.gait": g, "terrain.density": _num(d), "commands": command}
            )["success_rate"]
            if not free > other:
                worse.append(f"{g} at {d:g}")
    if worse:
        return [
            f"At densities 0.2 and above the free gait's success rate is **not** higher "
            f"than: {', '.join(worse)}."
        ]
    return [
        "At every density from 0.2 up, the free gait's success rate is higher than each "
        "periodic gait's."
    ]


def balance_section(summary: Mapping[str, Any]) -> list[str]:
    rows = []
    tracking: dict[str, list[float]] = {"trajectory": [], "free": []}
    for terrain in ("flat", "rough 3 cm", "cells 0.2"):
        for command in ("straight", "arc r=0.5", "crab 90 deg"):
            row = [terrain, command]
            for balance in ("trajectory", "free"):
                c = _cell(
                    summary,
                    **{"controller.balance": balance, "terrain": terrain, "commands": command},
                )
                row += [_median(c, "tracking_error_max_m", 1000, 1), _rate(c)]
                tracking[balance].append(c["metrics"]["tracking_error_max_m"]["median"])
            rows.append(row)
    kept = sum(1 for a, b in zip(tracking["trajectory"], tracking["free"], strict=True) if a <= b)
    verdict = (
        f"Trajectory balance tracks at least as closely as trajectory-free balance in {kept} "
        f"of {len(rows)} rows; its largest median tracking error is "
        f"{1000 * max(tracking['trajectory']):.1f} mm, trajectory-free balance's "
        f"{1000 * max(tracking['free']):.1f} mm."
    )
    return [
        "## Trajectory balance (eq. 7) against trajectory-free balance (eq. 5)",
        "",
        "Largest distance of the body centre from the commanded path [mm] (median over "
        "terrains, bootstrap 95 % interval) and success rate. The paper's claim is that the "
        "balance constrained to the trajectory keeps the robot on its path despite the "
        "footholds that terrain imposes.",
        "",
        *_table(
            [
                "terrain",
                "command",
                "trajectory: tracking [mm]",
                "trajectory: success",
                "free: tracking [mm]",
                "free: success",
            ],
            rows,
        ),
        "",
        verdict,
        "",
    ]


def delay_section(summary: Mapping[str, Any]) -> list[str]:
    rows = []
    series: dict[str, list[float]] = {
        "duty_factor": [],
        "mean_speed_mps": [],
        "min_stability_margin_m": [],
        "longitudinal_margin_min_m": [],
    }
    for d in DELAYS:
        c = _cell(summary, **{"controller.duty_delay": _num(d)})
        rows.append(
            [
                f"{d:g}",
                _median(c, "duty_factor", 1, 3),
                _median(c, "mean_speed_mps"),
                _median(c, "min_stability_margin_m", 1000, 1),
                _median(c, "longitudinal_margin_min_m", 1000, 1),
                _median(c, "energy_margin_min_m", 1000, 1),
            ]
        )
        for key in series:
            series[key].append(c["metrics"][key]["median"])

    def trend(values: list[float], scale: float, unit: str) -> str:
        steps = np.diff(values)
        span = f"{scale * values[0]:.3g} to {scale * values[-1]:.3g}{unit}"
        if np.all(steps > 0):
            return f"rises at every step ({span})"
        if np.all(steps < 0):
            return f"falls at every step ({span})"
        overall = "rises" if values[-1] > values[0] else "falls"
        return f"{overall} overall ({span}), though not at every step"

    verdict = (
        f"With more delay the duty factor {trend(series['duty_factor'], 1, '')}; the speed "
        f"{trend(series['mean_speed_mps'], 1, ' m/s')}; the least static margin "
        f"{trend(series['min_stability_margin_m'], 1000, ' mm')}; and the least "
        f"longitudinal margin {trend(series['longitudinal_margin_min_m'], 1000, ' mm')}."
    )
    return [
        "## The delay: duty factor, speed and margins",
        "",
        "Free gait, hexapod on rough ground (2 cm amplitude), straight, 10 s; `duty_delay` "
        "is the wait after a leg is allowed to step before it lifts. Medians over terrains.",
        "",
        *_table(
            [
                "delay [s]",
                "duty factor",
                "speed [m/s]",
                "static margin min [mm]",
                "longitudinal min [mm]",
                "energy min [mm]",
            ],
            rows,
        ),
        "",
        verdict,
        "",
    ]
