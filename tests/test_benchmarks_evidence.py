"""The tracking, storm and random-stance benchmark scripts: arguments and pure helpers.

No test here runs a long episode; the scripts' figures are in docs/mujoco.md.
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from freegait.command import schedule_from_tables
from freegait.scenario import scenario_from_dict

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"
if str(BENCHMARKS) not in sys.path:  # the scripts import their sibling cli_args
    sys.path.append(str(BENCHMARKS))


def _load(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"bench_{name}", BENCHMARKS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


tracking = _load("tracking")
storm = _load("storm")
stances = _load("random_stances")
holes = _load("hole_stance")
demo_seeds = _load("demo_seeds")
cli_args = _load("cli_args")


@pytest.mark.parametrize(("script", "args", "field"), [
    ("tracking", ["--sim", "webots"], "--sim"),
    ("tracking", ["--duration", "0"], "--duration"),
    ("tracking", ["--workers", "0"], "--workers"),
    ("storm", ["--minutes", "-1"], "--minutes"),
    ("storm", ["--minutes", "nan"], "--minutes"),
    ("storm", ["--seed", "-3"], "--seed"),
    ("storm", ["--seen-footholds", "-1"], "--seen-footholds"),
    ("random_stances", ["--n", "0"], "--n"),
    ("random_stances", ["--least", "0"], "--least"),
    ("random_stances", ["--workers", "two"], "--workers"),
    ("random_stances", ["--robots", "dog"], "--robots"),
    ("hole_stance", ["--densities", "1.0"], "--densities"),
    ("hole_stance", ["--seeds", "0"], "--seeds"),
    ("hole_stance", ["--set", "speed"], "--set"),
    ("hole_stance", ["--set", "speed=[1,"], "--set"),
    ("hole_stance", ["--commands", "zigzag"], "--commands"),
    ("hole_stance", ["--seen-footholds", "-0.01"], "--seen-footholds"),
    ("hole_stance", ["--seen-footholds", "nan"], "--seen-footholds"),
])
def test_bad_arguments_exit_2_naming_the_option(
    script: str, args: list[str], field: str, capsys: pytest.CaptureFixture[str]
) -> None:
    module = {"tracking": tracking, "storm": storm, "random_stances": stances,
              "hole_stance": holes}[script]
    with pytest.raises(SystemExit) as exc:
        module.parser().parse_args(args)
    assert exc.value.code == 2
    err = capsys.readouterr()
    assert err.out == "" and "Traceback" not in err.err
    errors = [line for line in err.err.splitlines() if "error:" in line]  # after the usage
    assert len(errors) == 1 and f"error: argument {field}" in errors[0]


def test_tracking_cases_are_the_crabs_and_the_two_arcs() -> None:
    got = tracking.cases()
    straight = [crab for radius, crab in got if math.isinf(radius)]
    assert straight == pytest.approx(np.arange(0.0, 3.01, 0.3))
    assert [c for c in got if not math.isinf(c[0])] == [(0.4, 0.5), (1.0, 0.5)]
    for radius, crab in got:
        scenario = scenario_from_dict(tracking.scenario_dict("kinematic", radius, crab, 10.0))
        assert scenario.terrain_kind == "flat"
        assert scenario.schedule.commands[0].crab == crab


def test_tracking_pass_needs_both_errors_below_their_limits() -> None:
    def m(tracking_m: float, heading: float) -> dict[str, float]:
        return {"tracking_error_max_m": tracking_m, "heading_error_max_rad": heading}

    assert tracking.passes(m(0.029, 0.049), 0.03, 0.05)
    assert not tracking.passes(m(0.03, 0.0), 0.03, 0.05)
    assert not tracking.passes(m(0.0, 0.05), 0.03, 0.05)


def test_storm_is_deterministic_for_a_seed_and_differs_across_seeds() -> None:
    a = storm.storm_commands(np.random.default_rng(5), 120.0)
    b = storm.storm_commands(np.random.default_rng(5), 120.0)
    c = storm.storm_commands(np.random.default_rng(6), 120.0)
    assert a == b
    assert a != c


def test_storm_changes_every_2_to_4_s_within_the_controller_limits() -> None:
    duration = 600.0
    cmds = storm.storm_commands(np.random.default_rng(0), duration)
    times = np.array([c["t"] for c in cmds])
    assert times[0] == 0.0 and times[-1] < duration
    gaps = np.diff(times)
    assert np.all(gaps >= 2.0 - 1e-3) and np.all(gaps <= 4.0 + 1e-3)
    assert len(cmds) == pytest.approx(duration / 3.0, rel=0.15)
    commands = schedule_from_tables(cmds).commands  # every table is a valid command
    for cmd in commands:
        assert abs(cmd.crab) <= math.pi
        assert cmd.max_speed == math.inf or cmd.max_speed <= math.hypot(0.3, 0.2)
        assert cmd.max_yaw_rate == math.inf or cmd.max_yaw_rate <= 0.5
    stops = sum(c.is_stop for c in commands)
    assert stops == pytest.approx(storm.STOP_SHARE * len(cmds), abs=0.06 * len(cmds))
    spots = [c for c in commands if c.radius == 0.0 and not c.is_stop]
    assert {math.copysign(1.0, c.radius) for c in spots} == {-1.0, 1.0}  # both directions


def test_storm_scenario_is_rough_ground_with_cells() -> None:
    scenario = scenario_from_dict(storm.scenario_dict("mujoco", 1.0, 3))
    assert scenario.duration == 60.0
    assert scenario.terrain_kind == "forbidden_cells"
    assert scenario.terrain_params["density"] == 0.15
    assert scenario.terrain_params["cell"] == 0.05
    assert scenario.terrain_params["base"]["amplitude"] == 0.02


def test_tracking_controller_settings_reach_the_scenario() -> None:
    data = tracking.scenario_dict("mujoco", 0.4, 0.5, 10.0, {"speed": 0.1, "foot_radius": 0.0})
    scenario = scenario_from_dict(data)
    assert (scenario.controller.speed, scenario.controller.foot_radius) == (0.1, 0.0)
    default = scenario_from_dict(tracking.scenario_dict("mujoco", 0.4, 0.5, 10.0))
    assert default.controller.speed > 0.1


def test_storm_controller_settings_reach_the_scenario() -> None:
    scenario = scenario_from_dict(storm.scenario_dict("mujoco", 1.0, 3, {"righting_tilt": 0.0}))
    assert scenario.controller.righting_tilt == 0.0
    assert scenario_from_dict(storm.scenario_dict("mujoco", 1.0, 3)).controller.righting_tilt > 0


@pytest.mark.parametrize(("module", "setting", "field"), [
    (storm, "bogus=1", "controller.bogus"),
    (tracking, "foot_radius=-1", "controller.foot_radius"),
    (storm, "righting_tilt=-1", "controller.righting_tilt"),
    (demo_seeds, "speed=0", "controller.speed"),
])
def test_storm_and_demo_seeds_bad_setting_is_one_line_exit_2_before_any_run(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
    module: ModuleType, setting: str, field: str,
) -> None:
    err = _refused_before_any_run(capsys, monkeypatch, module, ["--set", setting])
    assert err.count("\n") == 1 and "--set" in err and field in err


def _refused_before_any_run(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch,
    module: ModuleType, args: list[str],
) -> str:
    """Run ``module.main()`` with ``args``, which it must refuse with exit code 2 before
    starting any episode; its stderr."""
    monkeypatch.setattr(sys, "argv", ["script.py", *args])
    monkeypatch.setattr(module, "ProcessPoolExecutor", None)  # no run may start
    with pytest.raises(SystemExit) as exc:
        module.main()
    assert exc.value.code == 2
    return capsys.readouterr().err


def test_ratio_summary_counts_short_segments_and_skips_none() -> None:
    got = storm.ratio_summary([None, 0.5, 1.0, 0.7, None], least=0.6)
    assert got == {"compared": 3, "short": 1, "min": 0.5, "median": 0.7}
    assert storm.ratio_summary([None])["compared"] == 0


def test_stance_scenarios_cover_every_robot_and_ground() -> None:
    for ground in stances.GROUNDS:
        for robot in ("hexapod", "octopod", "quadruped"):
            scenario = scenario_from_dict(stances.scenario_dict("kinematic", robot, ground, 4, 6.0))
            assert scenario.robot_model == robot
            assert scenario.initial == "random" and scenario.initial_seed == 4
    a = scenario_from_dict(stances.scenario_dict("kinematic", "hexapod", "flat", 1, 6.0))
    b = scenario_from_dict(stances.scenario_dict("kinematic", "hexapod", "flat", 2, 6.0))
    robot = a.build_robot()
    assert not np.allclose(a.initial_feet(robot), b.initial_feet(robot))


def test_stance_summary_passes_on_net_displacement_and_no_fall() -> None:
    runs = {0: {"displacement_m": 0.5, "falls": 0}, 1: {"displacement_m": 0.29, "falls": 0},
            2: {"displacement_m": 0.8, "falls": 1}, 3: {"displacement_m": 0.3, "falls": 0}}
    got = stances.cell_summary(runs, 0.3)
    assert got["runs"] == 4 and got["passed"] == 2 and got["falls"] == 1
    assert got["failing"] == [1, 2]
    assert got["min_m"] == 0.29 and got["median_m"] == pytest.approx((0.3 + 0.5) / 2)


def test_hole_stance_scenarios_are_the_study_shape_with_the_settings_given() -> None:
    settings = dict(holes.parser().parse_args(
        ["--set", "speed=0.1", "--set", 'gait="tripod_adaptive"']).set)
    assert settings == {"speed": 0.1, "gait": "tripod_adaptive"}
    for commands in holes.COMMANDS:
        scenario = scenario_from_dict(
            holes.scenario_dict("mujoco", 0.3, 7, commands, 15.0, settings))
        assert scenario.terrain_kind == "forbidden_cells"
        assert scenario.terrain_params["density"] == 0.3
        assert scenario.terrain_params["seed"] == 7
        assert scenario.controller.speed == 0.1 and scenario.controller.gait == "tripod_adaptive"
    turn = scenario_from_dict(holes.scenario_dict("kinematic", 0.2, 0, "turn", 15.0, {}))
    assert turn.schedule.times == (0.0, 5.0) and turn.schedule.commands[1].radius == 0.5


def test_hole_stance_bad_setting_is_one_line_exit_2_before_any_run(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(sys, "argv", ["hole_stance.py", "--set", "spead=0.1"])
    monkeypatch.setattr(holes, "ProcessPoolExecutor", None)  # no run may start
    with pytest.raises(SystemExit) as exc:
        holes.main()
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--set" in err and "controller.spead" in err


def test_hole_stance_summary_counts_and_means() -> None:
    def run(falls: int, stalled: bool, stance: float, longest: float,
            refusals: int = 3) -> dict[str, object]:
        return {"falls": falls, "stalled": stalled, "displacement_m": 1.0,
                "hole_stance_s": stance, "longest_hole_stance_s": longest,
                "foothold_retries": refusals}

    got = holes.summary([run(0, False, 0.5, 0.3), run(1, True, 8.0, 5.0, 9),
                         run(0, True, 4.0, 1.0), run(0, False, 2.5, 2.5, 0)])
    assert (got["runs"], got["succeed"], got["fell"], got["stalled"]) == (4, 2, 1, 2)
    assert got["refusals_per_run"] == pytest.approx((3 + 9 + 3 + 0) / 4)
    assert got["hole_stance_s"] == pytest.approx(15.0)
    assert got["hole_stance_ok_s"] == pytest.approx(1.5)
    assert got["hole_stance_failed_s"] == pytest.approx(6.0)
    assert (got["held_ok"], got["held_failed"]) == (1, 1)
    assert holes.summary([run(1, False, 0.0, 0.0)])["hole_stance_ok_s"] is None


def test_demo_seeds_reads_ranges_and_comma_lists() -> None:
    assert cli_args.seed_list("3") == [3]
    assert cli_args.seed_list("1-4") == [1, 2, 3, 4]
    assert cli_args.seed_list("12, 55,60-62") == [12, 55, 60, 61, 62]


@pytest.mark.parametrize("text", ["x", "5-2", "1,,3", "-4"])
def test_demo_seeds_bad_seed_list_is_one_line_exit_2_before_any_run(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, text: str,
) -> None:
    err = _refused_before_any_run(capsys, monkeypatch, demo_seeds, ["--seeds", text])
    assert "--seeds" in err and "such as 1-20" in err
