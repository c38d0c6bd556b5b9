"""The results page's table helpers and verdicts, on synthetic sweep summaries."""

import pytest

from freegait.errors import ConfigError
from freegait.results import (
    DENSITIES,
    GAITS,
    ResultsConfig,
    _cell,
    _claim,
    _median,
    _num,
    _rate,
    study_spec,
)
from freegait.results.config import DELAYS
from freegait.results.studies import STUDIES, episodes_data, scenario_data
from freegait.scenario import scenario_from_dict


def cell(values, rate, speed=0.1):
    return {
        "values": values,
        "success_rate": rate,
        "success_ci95": [max(rate - 0.1, 0.0), min(rate + 0.1, 1.0)],
        "metrics": {"mean_speed_mps": {"median": speed, "ci95": [speed - 0.01, speed + 0.01]}},
    }


def summary(free_rate, other_rate):
    cells = []
    for g in GAITS:
        for d in DENSITIES:
            rate = free_rate if g == "free" else other_rate
            cells.append(cell({"controller.gait": g, "terrain.density": _num(d),
                               "commands": "straight"}, rate))
    return {"cells": cells}


def test_claim_is_checked_against_the_table():
    assert "higher than each" in _claim(summary(1.0, 0.5), "straight")[0]
    refuted = _claim(summary(0.5, 0.5), "straight")[0]
    assert "**not**" in refuted and "tripod at 0.2" in refuted


def test_cells_and_formatting():
    s = summary(0.9, 0.2)
    c = _cell(s, **{"controller.gait": "wave", "terrain.density": _num(0.3),
                    "commands": "straight"})
    assert _rate(c) == "0.20 [0.10, 0.30]"
    assert _median(c, "mean_speed_mps", 1000, 1) == "100.0 [90.0, 110.0]"
    assert _median(c, "energy_margin_min_m") == "-"
    with pytest.raises(KeyError):
        _cell(s, **{"controller.gait": "gallop"})


def test_the_study_sweeps_are_valid_sweep_files():
    cfg = ResultsConfig(seeds=2, duration=2.0)
    sizes = {name: study_spec(name, cfg) for name in STUDIES}
    assert {s.name for s in sizes.values()} == {"gaits", "balance", "delay", "stances"}
    from freegait.sweep.grid import check_axes, expand

    for spec in sizes.values():
        check_axes(spec)  # every axis value is a valid scenario field
    # Every gait, density and command, on `seeds` terrains each.
    assert len(expand(sizes["gaits"])) == len(GAITS) * len(DENSITIES) * 2 * cfg.seeds
    assert sizes["gaits"].base["duration"] == 2.0
    assert len(expand(sizes["stances"])) == 100
    axes = {a.name: a.values for a in sizes["gaits"].axes}
    assert axes["controller.gait"] == GAITS and axes["terrain.density"] == DENSITIES
    assert {a.name: a.values for a in sizes["delay"].axes}["controller.duty_delay"] == DELAYS
    # Seeds scale with the option, with a floor: balance max(5, seeds // 3).
    assert len(study_spec("balance", ResultsConfig(seeds=30)).axes[-1].values) == 10
    assert len(sizes["balance"].axes[-1].values) == 5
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
