"""``freegait results``: regenerate docs/results.md from sweeps, episodes and benchmarks.

Every figure in the page comes from a run of this command on the committed code. The
sweeps are kept in a work directory and are resumable, like any sweep: stopping the
command and starting it again finishes only what is missing.
"""

from __future__ import annotations

import datetime as _dt
import math
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from freegait.errors import ConfigError
from freegait.outputs import write_atomic

GAITS = ("free", "tripod", "ripple", "wave")
DENSITIES = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)
DELAYS = (0.0, 0.05, 0.1, 0.2, 0.3, 0.5)


@dataclass(frozen=True)
class ResultsConfig:
    """How big the study is.

    Attributes:
        seeds: terrains per grid cell of the gait comparison (the issue asks for 30).
        duration: episode length [s] of the terrain sweeps.
        workers: parallel episodes (``None``: all cores).
        mujoco: also run the MuJoCo episodes.
    """

    seeds: int = 30
    duration: float = 15.0
    workers: int | None = None
    mujoco: bool = True

    def __post_init__(self) -> None:
        if not isinstance(self.seeds, int) or self.seeds < 1:
            raise ConfigError("seeds", f"must be an integer >= 1, got {self.seeds!r}")
        if not (isinstance(self.duration, (int, float)) and math.isfinite(self.duration)):
            raise ConfigError(
                "duration", f"must be a finite number of seconds, got {self.duration!r}"
            )
        if self.workers is not None and (
            isinstance(self.workers, bool) or not isinstance(self.workers, int) or self.workers < 1
        ):
            raise ConfigError("--workers", f"must be an integer >= 1, got {self.workers!r}")
        if self.duration <= 0:
            raise ConfigError("duration", f"must be > 0 s, got {self.duration!r}")


STRAIGHT = "[{ t = 0.0, radius = inf }]"
TURN = "[{ t = 0.0, radius = inf }, { t = 3.0, radius = 0.5 }]"


def gait_sweep(cfg: ResultsConfig) -> str:
    densities = ", ".join(repr(d) for d in DENSITIES)
    gaits = ", ".join(f'"{g}"' for g in GAITS)
    return f"""name = "gaits"
[base]
duration = {cfg.duration!r}
[base.terrain]
kind = "forbidden_cells"
cell = 0.04
[[base.commands]]
t = 0.0
radius = inf
[axes]
"controller.gait" = [{gaits}]
"terrain.density" = [{densities}]
"commands" = [{STRAIGHT}, {TURN}]
"terrain.seed" = {{ range = {cfg.seeds} }}
[labels]
commands = ["straight", "turn"]
[success]
distance_m = 0.5
"""


def balance_sweep(cfg: ResultsConfig) -> str:
    seeds = max(5, cfg.seeds // 3)
    return f"""name = "balance"
[base]
duration = {cfg.duration!r}
[[base.commands]]
t = 0.0
radius = inf
[axes]
"controller.balance" = ["trajectory", "free"]
"terrain" = [
  {{ kind = "flat" }},
  {{ kind = "rough", amplitude = 0.03, wavelength = 0.3 }},
  {{ kind = "forbidden_cells", density = 0.2, cell = 0.04 }},
]
"commands" = [
  [{{ t = 0.0, radius = inf }}],
  [{{ t = 0.0, radius = 0.5 }}],
  [{{ t = 0.0, radius = inf, crab = 1.5707963267948966 }}],
]
"seed" = {{ range = {seeds} }}
[labels]
terrain = ["flat", "rough 3 cm", "cells 0.2"]
commands = ["straight", "arc r=0.5", "crab 90 deg"]
[success]
distance_m = 0.5
"""


def delay_sweep(cfg: ResultsConfig) -> str:
    seeds = max(3, cfg.seeds // 6)
    delays = ", ".join(repr(d) for d in DELAYS)
    return f"""name = "delay"
[base]
duration = 10.0
[base.terrain]
kind = "rough"
amplitude = 0.02
[[base.commands]]
t = 0.0
radius = inf
[axes]
"controller.duty_delay" = [{delays}]
"terrain.seed" = {{ range = {seeds} }}
[success]
distance_m = 0.3
"""


def stance_sweep(cfg: ResultsConfig) -> str:
    return """name = "stances"
[base]
duration = 4.0
[base.initial]
feet = "random"
[[base.commands]]
t = 0.0
radius = inf
[axes]
"initial.seed" = { range = 100 }
[success]
distance_m = 0.3
"""


# ---- running ------------------------------------------------------------------------------
def _log(message: str) -> None:
    print(f"freegait: results: {message}", file=sys.stderr)


def _sweep(text: str, work: Path, cfg: ResultsConfig, progress: bool) -> dict[str, Any]:
    from freegait.sweep import run_sweep
    from freegait.sweep.spec import load_sweep

    spec = load_sweep(text)
    out = work / spec.name
    outcome = run_sweep(spec, out, workers=cfg.workers, force=True, progress=progress)
    _log(f"sweep {spec.name}: {outcome.total} episodes ({outcome.ran} run now) in {out}")
    return outcome.summary


def _episode(text: str) -> dict[str, Any]:
    from freegait.run import run_episode
    from freegait.scenario import load_scenario

    result = run_episode(load_scenario(text), progress=False)
    return {"metrics": result.metrics, "meta": result.log.meta, "log": result.log}


def _cells(summary: Mapping[str, Any], **values: str) -> list[Mapping[str, Any]]:
    return [c for c in summary["cells"] if all(c["values"].get(k) == v for k, v in values.items())]


def _cell(summary: Mapping[str, Any], **values: str) -> Mapping[str, Any]:
    found = _cells(summary, **values)
    if len(found) != 1:
        raise KeyError(f"{len(found)} cells match {values}")
    return found[0]


def _median(cell: Mapping[str, Any], metric: str, scale: float = 1.0, digits: int = 3) -> str:
    m = cell["metrics"].get(metric)
    if not m or m["median"] is None:
        return "-"
    lo, hi = m["ci95"]
    return f"{scale * m['median']:.{digits}f} [{scale * lo:.{digits}f}, {scale * hi:.{digits}f}]"


def _rate(cell: Mapping[str, Any]) -> str:
    lo, hi = cell["success_ci95"]
    return f"{cell['success_rate']:.2f} [{lo:.2f}, {hi:.2f}]"


def _table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return out


def _fmt(value: Any, digits: int = 3) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{float(value):.{digits}f}"


# ---- sections -----------------------------------------------------------------------------
def flat_ground_section() -> list[str]:
    straight = "duration = 12.0\n[[commands]]\nt = 0.0\nradius = inf\n"
    free = _episode(straight)
    tripod = _episode(straight + '[controller]\ngait = "tripod"\n')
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
    theoretical = log.meta["stroke"] / log.meta["swing_time"]
    fm, tm = free["metrics"], tripod["metrics"]
    rows = [
        ["stroke (progress per support phase)", f"{log.meta['stroke']:.4f} m"],
        ["swing time", f"{log.meta['swing_time']:.2f} s"],
        ["theoretical tripod speed (stroke / swing time)", f"{theoretical:.3f} m/s"],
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
        "reference stance.",
        "",
        *_table(["quantity", "value"], rows),
        "",
    ]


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
        lines += [f"### Success rate, {command}", ""]
        rows = []
        for d in DENSITIES:
            rows.append(
                [f"{d:g}"]
                + [
                    _rate(
                        _cell(
                            summary,
                            **{
                                "controller.gait": g,
                                "terrain.density": _num(d),
                                "commands": command,
                            },
                        )
                    )
                    for g in GAITS
                ]
            )
        lines += [*_table(["density", *GAITS], rows), ""]
        lines += [*_claim(summary, command), ""]
        lines += [f"### Median speed [m/s] and stability margins [mm], {command}", ""]
        rows = []
        for d in DENSITIES:
            for g in GAITS:
                c = _cell(
                    summary,
                    **{"controller.gait": g, "terrain.density": _num(d), "commands": command},
                )
                rows.append(
                    [
                        f"{d:g}",
                        g,
                        _median(c, "mean_speed_mps"),
                        _median(c, "min_stability_margin_m", 1000, 1),
                        _median(c, "longitudinal_margin_min_m", 1000, 1),
                        _median(c, "energy_margin_min_m", 1000, 1),
                        _median(c, "duty_factor", 1, 2),
                    ]
                )
        header = [
            "density",
            "gait",
            "speed",
            "static margin min",
            "longitudinal min",
            "energy min",
            "duty factor",
        ]
        lines += [*_table(header, rows), ""]
    return lines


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


def _num(value: float) -> str:
    from freegait.sweep.spec import format_value

    return format_value(value)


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


def stance_section(summary: Mapping[str, Any], work: Path) -> list[str]:
    import csv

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
    def scenario(
        commands: str, terrain: str = "", sim: str = "mujoco", duration: float = 10.0
    ) -> str:
        return f'duration = {duration}\nsim = "{sim}"\n{terrain}\n{commands}'

    straight = "[[commands]]\nt = 0.0\nradius = inf\n"
    cases = [
        ("straight, flat", straight, ""),
        ("arc r = 0.5, flat", "[[commands]]\nt = 0.0\nradius = 0.5\n", ""),
        (
            "crab 90 deg, flat",
            "[[commands]]\nt = 0.0\nradius = inf\ncrab = 1.5707963267948966\n",
            "",
        ),
        ("straight, rough 3 cm", straight, '[terrain]\nkind = "rough"\namplitude = 0.03\n'),
        ("straight, cells 0.2", straight, '[terrain]\nkind = "forbidden_cells"\ndensity = 0.2\n'),
        ("straight, steps 3 cm", straight, '[terrain]\nkind = "steps"\nheight = 0.03\n'),
        (
            "straight, slope 10 deg",
            straight,
            '[terrain]\nkind = "slope"\nangle = 0.17453292519943295\n',
        ),
    ]
    rows = []
    for name, commands, terrain in cases:
        mj = _episode(scenario(commands, terrain))["metrics"]
        kin = _episode(scenario(commands, terrain, sim="kinematic"))["metrics"]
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


def write_results(
    out: str | Path, work: str | Path, cfg: ResultsConfig, progress: bool = True
) -> Path:
    """Run everything and write the results page atomically to ``out``."""
    from freegait.bench import machine

    out, work = Path(out), Path(work)
    work.mkdir(parents=True, exist_ok=True)
    steps: list[tuple[str, Callable[[], list[str]]]] = [
        ("flat ground", flat_ground_section),
        (
            "random stances",
            lambda: (_sweep(stance_sweep(cfg), work, cfg, progress), stance_section({}, work))[1],
        ),
        ("gaits", lambda: gait_section(_sweep(gait_sweep(cfg), work, cfg, progress), cfg)),
        ("balance", lambda: balance_section(_sweep(balance_sweep(cfg), work, cfg, progress))),
        ("delay", lambda: delay_section(_sweep(delay_sweep(cfg), work, cfg, progress))),
    ]
    if cfg.mujoco:
        steps.append(("mujoco", mujoco_section))
    steps.append(("benchmarks", lambda: bench_section(quick=cfg.seeds < 30)))
    m = machine()
    lines = [
        "# Results",
        "",
        "Regenerate this page with `make results` (`freegait results --out docs/results.md`). "
        f"Written {_dt.date.today().isoformat()} on {m['cpu']}, {m['cores']} cores, "
        f"Python {m['python']}, numpy {m['numpy']}, mujoco {m['mujoco']}.",
        "",
    ]
    for name, section in steps:
        _log(f"{name} ...")
        lines += section()
    out.parent.mkdir(parents=True, exist_ok=True)
    return write_atomic(out, "\n".join(lines) + "\n")
