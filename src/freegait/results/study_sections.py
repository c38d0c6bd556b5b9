"""The sections of the results page made from the sweeps' summaries.

Every study runs on both simulators (the ``sim`` axis); MuJoCo judges, the kinematic
numbers stand beside it. A study run without MuJoCo (``--no-mujoco``) shows ``-`` there.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from freegait.results.config import DELAYS, DENSITIES, GAITS, SIMS, ResultsConfig
from freegait.results.tables import _cells, _median, _num, _rate, _table

Summary = Mapping[str, Any]
SIM_NAMES = {"mujoco": "MuJoCo", "kinematic": "kinematic"}
#: The #8 goal of the scarce-foothold sweep: success at every density at least this.
SUCCESS_GOAL = 0.95
#: The foothold memory's goal: speed at density 0.4 over the flat-ground speed.
MEMORY_SPEED_GOAL = 0.5


def _find(summary: Summary, **values: str) -> Mapping[str, Any] | None:
    found = _cells(summary, **values)
    return found[0] if len(found) == 1 else None


def _sims(summary: Summary) -> tuple[str, ...]:
    present = {c["values"].get("sim") for c in summary["cells"]}
    return tuple(s for s in SIMS if s in present)


def _rate_of(cell: Mapping[str, Any] | None) -> str:
    return "-" if cell is None or cell["success_rate"] is None else _rate(cell)


def _med(cell: Mapping[str, Any] | None, metric: str, scale: float = 1.0, digits: int = 3) -> str:
    return "-" if cell is None else _median(cell, metric, scale, digits)


def _value(cell: Mapping[str, Any] | None, metric: str) -> float | None:
    if cell is None:
        return None
    value = cell["success_rate"] if metric == "success_rate" else (
        cell["metrics"].get(metric) or {}).get("median")
    return None if value is None else float(value)


def _gait_cell(summary: Summary, sim: str, gait: str, density: float,
               command: str) -> Mapping[str, Any] | None:
    return _find(summary, sim=sim, **{"controller.gait": gait, "terrain.density": _num(density),
                                      "commands": command})


# ---- (b) scarce footholds ------------------------------------------------------------------
def gait_section(summary: Summary, cfg: ResultsConfig) -> list[str]:
    lines = [
        "## Scarce footholds: free gait against the plain and the adaptive tripod",
        "",
        f"Hexapod on forbidden cells of 5 cm over rough ground (2 cm), {cfg.seeds} terrains "
        f"per cell, {cfg.duration:g} s episodes, straight ahead or a sudden 0.5 m-radius left "
        "turn at 2 s. Success: no fall, not stalled, and at least 0.5 m travelled. Success "
        "rates with Wilson 95 % intervals; medians with bootstrap 95 % intervals. "
        "`tripod` lifts on its clock; `tripod_adaptive` lifts a group only once the other "
        "group has touched down and the stance would stay stable (docs/controller.md). All "
        "three share the AEPs, the foothold search, the swing and the balance.",
        "",
    ]
    for command in ("straight", "turn"):
        lines += _gait_tables(summary, command)
    return lines


def _gait_tables(summary: Summary, command: str) -> list[str]:
    sims = _sims(summary)
    header = ["density", *(f"{g} ({SIM_NAMES[s]})" for s in sims for g in GAITS)]
    rows = [[f"{d:g}", *(_rate_of(_gait_cell(summary, s, g, d, command))
                         for s in sims for g in GAITS)] for d in DENSITIES]
    lines = [f"### Success rate, {command}", "", *_table(header, rows), ""]
    lines += [*(_claim(summary, command, s) for s in sims), ""]
    rows = []
    for d in DENSITIES:
        for g in GAITS:
            cells = [_gait_cell(summary, s, g, d, command) for s in sims]
            rows.append([f"{d:g}", g,
                         *(_med(c, "mean_speed_mps") for c in cells),
                         *(_med(c, "tracking_error_max_m", 1000, 1) for c in cells),
                         *(_med(c, "duty_factor", 1, 2) for c in cells)])
    header = ["density", "gait", *(f"speed [m/s] ({SIM_NAMES[s]})" for s in sims),
              *(f"tracking [mm] ({SIM_NAMES[s]})" for s in sims),
              *(f"duty factor ({SIM_NAMES[s]})" for s in sims)]
    return [*lines, f"### Median speed, tracking error and duty factor, {command}", "",
            *_table(header, rows), ""]


def _claim(summary: Summary, command: str, sim: str) -> str:
    """The verdict of one command and simulator: the free gait's success rate against each
    periodic gait's at every density, and against the goal."""
    worse = []
    lowest = (2.0, 0.0)
    for d in DENSITIES:
        free = _value(_gait_cell(summary, sim, "free", d, command), "success_rate")
        if free is None:
            continue
        lowest = min(lowest, (free, d))
        for g in GAITS[1:]:
            other = _value(_gait_cell(summary, sim, g, d, command), "success_rate")
            if other is not None and not free > other:
                worse.append(f"{g} at {d:g}")
    where = SIM_NAMES[sim]
    versus = (f"the free gait's success rate is **not** higher than {', '.join(worse)}"
              if worse else "the free gait's success rate is higher than each tripod's at "
              "every density")
    goal = "meets" if lowest[0] >= SUCCESS_GOAL else "does **not** meet"
    return (f"- {where}: {versus}; its lowest rate is {lowest[0]:.2f} (density "
            f"{lowest[1]:g}), which {goal} the goal of {SUCCESS_GOAL:g} at every density.")


# ---- (a) sudden command changes ------------------------------------------------------------
TRANSITION_GAITS = ("free", "tripod_adaptive", "tripod")


def transition_section(summary: Summary) -> list[str]:
    sims = _sims(summary)
    rows = []
    for s in sims:
        for g in TRANSITION_GAITS:
            c = _find(summary, sim=s, **{"controller.gait": g})
            rows.append([SIM_NAMES[s], g, _rate_of(c),
                         _med(c, "transition_accel_peak_mps2", 1, 2),
                         _med(c, "steady_accel_p95_mps2", 1, 2),
                         _med(c, "transition_tracking_error_m", 1000, 1),
                         _med(c, "tracking_error_max_m", 1000, 1)])
    verdicts = [_transition_verdict(summary, s) for s in sims]
    return [
        "## Sudden command changes",
        "",
        "Hexapod on rough ground (2 cm), 8 s: straight, then at 2 s a 0.5 m left arc, at 4 s "
        "crabbing at 90 degrees, at 6 s a 0.5 m right arc; 30 terrains per gait. The body's "
        "horizontal acceleration is the second difference of its position over 0.1 s; its "
        "peak within 1 s after each change, the 95th percentile over the whole walk (the "
        "steady level), the largest distance from the new command's path within 1 s after a "
        "change, and over the whole episode. Medians over terrains, bootstrap 95 % intervals.",
        "",
        *_table(["simulator", "gait", "success", "peak after a change [m/s^2]",
                 "steady p95 [m/s^2]", "tracking after a change [mm]",
                 "tracking, whole walk [mm]"], rows),
        "",
        *verdicts,
        "",
    ]


def _compare(a: Mapping[str, Any] | None, b: Mapping[str, Any] | None, metric: str) -> str:
    """``lower``, ``higher`` or ``no different`` for the median of ``metric`` in ``a``
    against ``b``: different only when their bootstrap 95 % intervals do not overlap."""
    ma, mb = ((c or {}).get("metrics", {}).get(metric) or {} for c in (a, b))
    if not ma.get("ci95") or not mb.get("ci95"):
        return "not comparable"
    (alo, ahi), (blo, bhi) = ma["ci95"], mb["ci95"]
    if ahi < blo:
        return "lower"
    if alo > bhi:
        return "higher"
    return "no different (intervals overlap)"


def _transition_verdict(summary: Summary, sim: str) -> str:
    def at(gait: str) -> Mapping[str, Any] | None:
        return _find(summary, sim=sim, **{"controller.gait": gait})

    free = at("free")
    parts = []
    for g in TRANSITION_GAITS[1:]:
        other = at(g)
        if free is None or other is None:
            continue
        peak = [_value(c, "transition_accel_peak_mps2") or 0.0 for c in (free, other)]
        track = [1000 * (_value(c, "transition_tracking_error_m") or 0.0) for c in (free, other)]
        parts.append(
            f"against {g}, its peak acceleration after a change is "
            f"{_compare(free, other, 'transition_accel_peak_mps2')} ({peak[0]:.2f} vs "
            f"{peak[1]:.2f} m/s^2) and its tracking error after a change "
            f"{_compare(free, other, 'transition_tracking_error_m')} ({track[0]:.1f} vs "
            f"{track[1]:.1f} mm), success {_value(free, 'success_rate'):.2f} vs "
            f"{_value(other, 'success_rate'):.2f}")
    return f"- {SIM_NAMES[sim]}: the free gait " + ("; ".join(parts) or "has no comparison") + "."


# ---- the foothold memory -------------------------------------------------------------------
def memory_section(summary: Summary, flat_speed: Mapping[str, float]) -> list[str]:
    """The free gait at density 0.4 with the felt-hole memory off and on; ``flat_speed``
    [m/s] per simulator, the same walk on flat ground."""
    rows, verdicts = [], []
    for s in _sims(summary):
        cells = {m: _find(summary, sim=s, **{"controller.hole_memory": m}) for m in ("0", "32")}
        for memory, label in (("0", "off"), ("32", "on (32 spots)")):
            c = cells[memory]
            speed = _value(c, "mean_speed_mps")
            of_flat = f"{speed / flat_speed[s]:.2f}" if speed is not None else "-"
            rows.append([SIM_NAMES[s], label, _rate_of(c), _med(c, "mean_speed_mps"), of_flat])
        on, off = cells["32"], cells["0"]
        speed_on, rate = _value(on, "mean_speed_mps"), _value(on, "success_rate")
        if speed_on is not None and rate is not None:
            share = speed_on / flat_speed[s]
            met = share >= MEMORY_SPEED_GOAL and rate >= SUCCESS_GOAL
            verdicts.append(
                f"- {SIM_NAMES[s]}: the speed with the memory is "
                f"{_compare(on, off, 'mean_speed_mps')} than without; "
                f"with the memory the free gait keeps {share:.2f} of its "
                f"flat-ground speed ({flat_speed[s]:.3f} m/s) at success {rate:.2f}; the goal "
                f"({MEMORY_SPEED_GOAL:g} of the speed at success {SUCCESS_GOAL:g}) is "
                + ("met." if met else "**not** met."))
    return [
        "## Holes and footholds felt, remembered",
        "",
        "Free gait on forbidden cells of 5 cm at density 0.4 over rough ground (2 cm), "
        "straight, 30 terrains; `hole_memory` keeps the last spots where a foot found no "
        "ground, and the last footholds that bore a foot (in the odometry frame), so that the "
        "legs that follow do not probe those holes again and, once refused, try those "
        "footholds first (docs/controller.md). Speed is the median mean speed; its share is "
        "of the same walk on flat ground.",
        "",
        *_table(["simulator", "memory", "success", "speed [m/s]", "share of flat speed"], rows),
        "",
        *verdicts,
        "",
    ]


# ---- (c) trajectory balance ----------------------------------------------------------------
BALANCE_COMMANDS = ("straight", "arc r=0.5", "crab 90 deg")


def balance_section(summary: Summary) -> list[str]:
    sims = _sims(summary)
    rows = []
    for command in BALANCE_COMMANDS:
        row = [command]
        for s in sims:
            for balance in ("trajectory", "free"):
                c = _find(summary, sim=s, **{"controller.balance": balance, "commands": command})
                row += [_med(c, "tracking_error_max_m", 1000, 1), _rate_of(c)]
        rows.append(row)
    header = ["command", *(f"{b}: {what} ({SIM_NAMES[s]})" for s in sims
                           for b in ("trajectory", "free") for what in ("tracking [mm]",
                                                                        "success"))]
    return [
        "## Trajectory balance (eq. 7) against trajectory-free balance (eq. 5)",
        "",
        "Hexapod on forbidden cells of 5 cm at density 0.2 over rough ground (2 cm), 30 "
        "terrains per cell. Largest distance of the body centre from the commanded path [mm] "
        "(median, bootstrap 95 % interval) and success rate. The paper's claim is that the "
        "balance constrained to the trajectory keeps the robot on its path despite the "
        "footholds that terrain imposes.",
        "",
        *_table(header, rows),
        "",
        *(_balance_verdict(summary, s) for s in sims),
        "",
    ]


def _balance_verdict(summary: Summary, sim: str) -> str:
    found = []
    for command in BALANCE_COMMANDS:
        t, f = (_find(summary, sim=sim, **{"controller.balance": b, "commands": command})
                for b in ("trajectory", "free"))
        if t is not None and f is not None:
            found.append((command, t, f))
    if not found:
        return f"- {SIM_NAMES[sim]}: no comparison."
    said = [f"{command}: {_compare(t, f, 'tracking_error_max_m')} "
            f"({1000 * (_value(t, 'tracking_error_max_m') or 0.0):.1f} vs "
            f"{1000 * (_value(f, 'tracking_error_max_m') or 0.0):.1f} mm)"
            for command, t, f in found]
    return (f"- {SIM_NAMES[sim]}: trajectory balance's tracking error against "
            f"trajectory-free balance's: {'; '.join(said)}.")


# ---- (d) the delay -------------------------------------------------------------------------
def delay_section(summary: Summary) -> list[str]:
    sims = _sims(summary)
    rows = []
    for d in DELAYS:
        cells = [_find(summary, sim=s, **{"controller.duty_delay": _num(d)}) for s in sims]
        rows.append([f"{d:g}",
                     *(_med(c, "duty_factor", 1, 3) for c in cells),
                     *(_med(c, "tripod_share", 1, 2) for c in cells),
                     *(_med(c, "mean_speed_mps") for c in cells),
                     *(_med(c, "longitudinal_margin_min_m", 1000, 1) for c in cells)])
    header = ["delay [s]", *(f"{what} ({SIM_NAMES[s]})" for what in
                             ("duty factor", "tripod share", "speed [m/s]",
                              "longitudinal min [mm]") for s in sims)]
    return [
        "## The delay: duty factor, the tripod, speed and margins",
        "",
        "Free gait, hexapod on rough ground (2 cm), straight, 30 terrains; `duty_delay` is "
        "the wait after a leg is allowed to step before it lifts. The tripod share is the "
        "share of the time with a leg in the air (after the first second) in which exactly "
        "one tripod is in the air. Medians over terrains.",
        "",
        *_table(header, rows),
        "",
        *(_delay_verdict(summary, s) for s in sims),
        "",
    ]


def _trend(values: Sequence[float], scale: float, unit: str) -> str:
    steps = np.diff(values)
    span = f"{scale * values[0]:.3g} to {scale * values[-1]:.3g}{unit}"
    if np.all(steps > 0):
        return f"rises at every step ({span})"
    if np.all(steps < 0):
        return f"falls at every step ({span})"
    overall = "rises" if values[-1] > values[0] else "falls"
    return f"{overall} overall ({span}), though not at every step"


def _delay_verdict(summary: Summary, sim: str) -> str:
    series: dict[str, list[float]] = {"duty_factor": [], "tripod_share": [],
                                      "mean_speed_mps": []}
    for d in DELAYS:
        c = _find(summary, sim=sim, **{"controller.duty_delay": _num(d)})
        for key, values in series.items():
            v = _value(c, key)
            if v is not None:
                values.append(v)
    if any(len(v) != len(DELAYS) for v in series.values()):
        return f"- {SIM_NAMES[sim]}: incomplete."
    share0 = series["tripod_share"][0]
    tripod = "emerges" if share0 >= 0.8 else "does **not** emerge"
    return (f"- {SIM_NAMES[sim]}: with more delay the duty factor "
            f"{_trend(series['duty_factor'], 1, '')} and the speed "
            f"{_trend(series['mean_speed_mps'], 1, ' m/s')}; with no delay the tripod {tripod} "
            f"(one tripod in the air {share0:.2f} of the time a leg is, "
            f"{series['tripod_share'][-1]:.2f} at {DELAYS[-1]:g} s).")
