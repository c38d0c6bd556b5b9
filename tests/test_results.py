"""The results page's table helpers and verdicts, on synthetic sweep summaries."""

import pytest

from freegait.errors import ConfigError
from freegait.results import (
    DENSITIES,
    GAITS,
    SIMS,
    ResultsConfig,
    _cell,
    _claim,
    _median,
    _num,
    _rate,
    study_spec,
)
from freegait.results.config import DELAYS
from freegait.results.sections import flat_ground_section
from freegait.results.studies import STUDIES, episodes_data, scenario_data
from freegait.results.study_sections import (
    balance_section,
    delay_section,
    gait_section,
    memory_section,
    transition_section,
)
from freegait.scenario import scenario_from_dict


def cell(values, rate, speed=0.1, **medians):
    metrics = {"mean_speed_mps": speed, **medians}
    return {
        "values": values,
        "success_rate": rate,
        "success_ci95": [max(rate - 0.1, 0.0), min(rate + 0.1, 1.0)],
        "metrics": {k: {"median": v, "ci95": [v - 0.01, v + 0.01]} for k, v in metrics.items()},
    }


def summary(free_rate, other_rate, sims=SIMS):
    cells = []
    for sim in sims:
        for g in GAITS:
            for d in DENSITIES:
                rate = free_rate if g == "free" else other_rate
                cells.append(cell({"sim": sim, "controller.gait": g, "terrain.density": _num(d),
                                   "commands": "straight"}, rate))
    return {"cells": cells}


def test_claim_is_checked_against_the_table():
    won = _claim(summary(1.0, 0.5), "straight", "mujoco")
    assert "higher than each tripod's" in won and "which meets the goal" in won
    refuted = _claim(summary(0.5, 0.5), "straight", "kinematic")
    assert refuted.startswith("- kinematic:")
    assert "**not** higher than tripod at 0.1" in refuted and "does **not** meet" in refuted


def test_gait_section_without_mujoco_shows_kinematic_only():
    lines = gait_section(summary(1.0, 0.2, sims=("kinematic",)), ResultsConfig(seeds=3))
    header = next(line for line in lines if line.startswith("| density | free"))
    assert "(kinematic)" in header and "MuJoCo" not in header
    # The turn was not in this summary: its rows show no numbers.
    turn = lines[lines.index("### Success rate, turn") + 4]
    assert set(turn.strip("| ").split(" | ")[1:]) == {"-"}


def test_cells_and_formatting():
    s = summary(0.9, 0.2)
    c = _cell(s, **{"sim": "mujoco", "controller.gait": "tripod_adaptive",
                    "terrain.density": _num(0.3), "commands": "straight"})
    assert _rate(c) == "0.20 [0.10, 0.30]"
    assert _median(c, "mean_speed_mps", 1000, 1) == "100.0 [90.0, 110.0]"
    assert _median(c, "energy_margin_min_m") == "-"
    with pytest.raises(KeyError):
        _cell(s, **{"controller.gait": "gallop"})


def test_transition_verdict_compares_peaks_and_tracking():
    # cell() gives every median an interval of +-0.01: 2.0 and 3.0 are apart, 0.010 and
    # 0.005 overlap.
    cells = [cell({"sim": "mujoco", "controller.gait": g}, 1.0,
                  transition_accel_peak_mps2=peak, transition_tracking_error_m=track)
             for g, peak, track in (("free", 2.0, 0.010), ("tripod_adaptive", 3.0, 0.005),
                                    ("tripod", 4.0, 0.040))]
    text = "\n".join(transition_section({"cells": cells}))
    assert ("against tripod_adaptive, its peak acceleration after a change is lower (2.00 vs "
            "3.00 m/s^2) and its tracking error after a change no different (intervals "
            "overlap) (10.0 vs 5.0 mm)") in text
    assert "against tripod, its peak acceleration after a change is lower (2.00 vs 4.00" in text
    assert "tracking error after a change lower (10.0 vs 40.0 mm)" in text


def test_memory_verdict_uses_the_flat_speed_and_both_goals():
    cells = [cell({"sim": "mujoco", "controller.hole_memory": m}, rate, speed)
             for m, rate, speed in (("0", 0.9, 0.05), ("32", 0.97, 0.08))]
    text = "\n".join(memory_section({"cells": cells}, {"mujoco": 0.2}))
    assert "keeps 0.40 of its flat-ground speed (0.200 m/s) at success 0.97" in text
    assert "the speed with the memory is higher than without" in text
    assert "**not** met" in text
    met = "\n".join(memory_section({"cells": cells}, {"mujoco": 0.15}))
    assert "keeps 0.53" in met and "is met." in met


def test_delay_verdict_sees_the_tripod_and_the_trend():
    cells = [cell({"sim": "kinematic", "controller.duty_delay": _num(d)}, 1.0, 0.25 - d / 4,
                  duty_factor=0.5 + d / 2, tripod_share=0.95 - d)
             for d in DELAYS]
    text = "\n".join(delay_section({"cells": cells}))
    assert "the duty factor rises at every step (0.5 to 0.75)" in text
    assert "the speed falls at every step" in text
    assert "with no delay the tripod emerges (one tripod in the air 0.95" in text


def test_balance_verdict_counts_commands():
    cells = [cell({"sim": "mujoco", "controller.balance": b, "commands": c}, 1.0,
                  tracking_error_max_m=err)
             for c, t, f in (("straight", 0.01, 0.02), ("arc r=0.5", 0.03, 0.02),
                             ("crab 90 deg", 0.01, 0.05))
             for b, err in (("trajectory", t), ("free", f))]
    text = "\n".join(balance_section({"cells": cells}))
    assert ("straight: no different (intervals overlap) (10.0 vs 20.0 mm); arc r=0.5: no "
            "different (intervals overlap) (30.0 vs 20.0 mm); crab 90 deg: lower (10.0 vs "
            "50.0 mm)") in text


def test_the_study_sweeps_are_valid_sweep_files():
    cfg = ResultsConfig(seeds=2, duration=2.0)
    specs = {name: study_spec(name, cfg) for name in STUDIES}
    assert {s.name for s in specs.values()} == set(STUDIES)
    from freegait.sweep.grid import check_axes, expand

    for spec in specs.values():
        check_axes(spec)  # every axis value is a valid scenario field
    # Every simulator, gait, density and command, on `seeds` terrains each.
    assert len(expand(specs["gaits"])) == 2 * len(GAITS) * len(DENSITIES) * 2 * cfg.seeds
    assert specs["gaits"].base["duration"] == 2.0
    assert len(expand(specs["stances"])) == 100
    axes = {a.name: a.values for a in specs["gaits"].axes}
    assert axes["controller.gait"] == GAITS and axes["terrain.density"] == DENSITIES
    assert axes["sim"] == ("kinematic", "mujoco")
    assert {a.name: a.values for a in specs["delay"].axes}["controller.duty_delay"] == DELAYS
    for name in ("transitions", "memory", "balance", "delay"):
        assert {a.name: a.values for a in specs[name].axes}["seed"] == (0, 1)
    kinematic = study_spec("balance", ResultsConfig(seeds=2, mujoco=False))
    assert {a.name: a.values for a in kinematic.axes}["sim"] == ("kinematic",)
    with pytest.raises(ConfigError):
        ResultsConfig(seeds=0)
    with pytest.raises(ConfigError) as err:
        ResultsConfig(workers=0)
    assert err.value.field == "--workers"


def test_the_single_episodes_are_valid_scenarios():
    data = episodes_data()
    scenario_from_dict(scenario_data(data["flat_ground"]))
    names = []
    for case in data["mujoco"]:
        s = scenario_from_dict(scenario_data(case, sim="mujoco"))
        assert s.sim == "mujoco" and s.duration == 10.0
        names.append(case["name"])
    assert "crab 90 deg, flat" in names and len(names) == 7


def test_flat_ground_section_takes_the_tripod_speed_over_the_swing_duration():
    lines = flat_ground_section()
    cells = {
        row.split(" | ")[0].strip("| "): row.split(" | ")[1].strip("| ")
        for row in lines if row.startswith("| ") and " | " in row
    }
    stroke = float(cells["stroke (progress per support phase)"].split()[0])
    duration, nominal = (
        float(v.strip("()s ")) for v in cells["swing duration (nominal swing time)"].split(" s ")
    )
    tripod = float(cells["theoretical tripod speed (stroke / swing duration)"].split()[0])
    assert duration > nominal  # the soft touch-down's slower last millimetres
    assert tripod == pytest.approx(stroke / duration, abs=6e-4)  # to the table's rounding
    settled = cells["free gait: speed after 2 s"]
    speed, share = float(settled.split()[0]), float(settled.split("**")[1])
    assert share == pytest.approx(speed / tripod, abs=0.01)
