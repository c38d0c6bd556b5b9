"""Scenario files: defaults, every field, initial stances, and errors that name the field."""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from freegait.command import DrivingCommand
from freegait.controller.config import ControllerConfig
from freegait.errors import ConfigError, ScenarioError
from freegait.robot import builtin_robot
from freegait.scenario import (
    Scenario,
    demo_scenario,
    demo_scenario_text,
    load_scenario,
    scenario_from_dict,
)
from freegait.sim.mujoco_options import MujocoOptions

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
GO = "[[commands]]\nt = 0.0\nradius = inf\n"

ISSUE_EXAMPLE = """
duration = 20.0
sim = "kinematic"
seed = 0
[robot]
model = "hexapod"
[terrain]
kind = "forbidden_cells"
density = 0.3
cell = 0.04
seed = 3
[controller]
balance = "trajectory"
[initial]
feet = "random"
seed = 1
[[commands]]
t = 0.0
radius = inf
crab = 0.0
"""


def test_defaults() -> None:
    s = load_scenario(GO)
    assert (s.duration, s.sim, s.seed, s.control_dt) == (20.0, "kinematic", 0, 0.01)
    assert s.robot_model == "hexapod"
    assert s.terrain_kind == "flat"
    assert s.controller == ControllerConfig()
    assert s.initial == "reference"
    assert s.initial_seed == 0
    assert s.n_ticks == 2000
    assert s.source == GO
    assert s.schedule.commands == (DrivingCommand(),)


def test_issue_example_loads() -> None:
    s = load_scenario(ISSUE_EXAMPLE)
    assert s.terrain_kind == "forbidden_cells"
    assert dict(s.terrain_params) == {"density": 0.3, "cell": 0.04, "seed": 3}
    assert s.build_terrain().describe()["density"] == 0.3
    assert s.initial == "random"
    assert s.initial_seed == 1
    assert s.controller.balance == "trajectory"


def test_seeds_default_to_the_scenario_seed() -> None:
    s = load_scenario('seed = 5\n[terrain]\nkind = "rough"\n' + GO)
    assert s.terrain_params["seed"] == 5
    assert s.initial_seed == 5
    flat = load_scenario('seed = 5\n[terrain]\nkind = "flat"\n' + GO)
    assert "seed" not in flat.terrain_params  # flat takes no seed


def test_command_forms() -> None:
    s = load_scenario(
        """
        [[commands]]
        t = 0.0
        radius = 0.5
        crab = 0.25
        max_speed = 0.1
        [[commands]]
        t = 1.5
        vx = 0.1
        vy = 0.1
        wz = -0.2
        [[commands]]
        t = 2.0
        radius = -0.0
        [[commands]]
        t = 3.0
        stop = true
        [[commands]]
        t = 4.0
        radius = -inf
        max_yaw_rate = 0.0
        """
    )
    c = s.schedule.commands
    assert s.schedule.times == (0.0, 1.5, 2.0, 3.0, 4.0)
    assert c[0] == DrivingCommand(0.5, 0.25, max_speed=0.1)
    assert c[1] == DrivingCommand.from_twist(0.1, 0.1, -0.2)
    assert c[1].radius == pytest.approx(-math.hypot(0.1, 0.1) / 0.2)
    assert c[2].radius == 0.0 and math.copysign(1.0, c[2].radius) == -1.0  # -0.0 kept
    assert c[3].is_stop
    assert c[4].radius == -math.inf and c[4].max_yaw_rate == 0.0


def test_controller_and_mujoco_tables() -> None:
    s = load_scenario(
        '[controller]\nspeed = 0.2\nduty_delay = 0.1\nbalance = "free"\nsearch_rings = 4\n'
        "[mujoco]\nphysics_dt = 0.001\nsettle_time = 0\nregion = [-2, 2, -2, 2]\n" + GO
    )
    assert s.controller == ControllerConfig(speed=0.2, duty_delay=0.1, balance="free",
                                            search_rings=4)
    assert s.mujoco == MujocoOptions(physics_dt=0.001, settle_time=0.0, region=(-2, 2, -2, 2))
    assert s.mujoco.region == (-2.0, -2.0 + 4.0, -2.0, 2.0)
    assert all(isinstance(x, float) for x in (s.mujoco.settle_time, *s.mujoco.region))


@pytest.mark.parametrize(
    ("text", "field", "needle"),
    [
        ("durations = 3\n" + GO, "durations", "allowed: duration, sim"),
        ("duration = -1.0\n" + GO, "duration", "> 0"),
        ("duration = nan\n" + GO, "duration", "NaN"),
        ("control_dt = 0\n" + GO, "control_dt", "> 0"),
        ('sim = "gazebo"\n' + GO, "sim", "kinematic, mujoco"),
        ("seed = -3\n" + GO, "seed", "integer >= 0"),
        ("seed = 1.5\n" + GO, "seed", "integer >= 0"),
        ("[robot]\nmodel = 3\n" + GO, "robot.model", "built-in"),
        ('[robot]\nmodel = "hexapod"\ncolour = "red"\n' + GO, "robot.colour", "allowed: model"),
        ('[robot]\nmodel = "spider"\n' + GO, "robot.model", "hexapod, octopod, quadruped"),
        ('[terrain]\nkind = "lava"\n' + GO, "terrain.kind", "flat, rough, forbidden_cells"),
        ('[terrain]\nkind = "rough"\nheight = 2\n' + GO, "terrain.height", "amplitude"),
        ('[terrain]\nkind = "rough"\namplitude = -0.1\n' + GO, "terrain.amplitude", ""),
        ('[terrain]\nkind = "slope"\nangle = nan\n' + GO, "terrain.angle", "NaN"),
        ("[controller]\nspeed = -0.3\n" + GO, "controller.speed", "> 0"),
        ("[controller]\nsped = 0.3\n" + GO, "controller.sped", "speed"),
        ('[controller]\nbalance = "wobbly"\n' + GO, "controller.balance", "trajectory, free"),
        ('[mujoco]\nsolver = "newton"\n' + GO, "mujoco.solver", "allowed: physics_dt"),
        ("[mujoco]\nregion = [1, 0, 0, 1]\n" + GO, "mujoco.region", "min < max"),
        ("[mujoco]\ntilt_limit = 0\n" + GO, "mujoco.tilt_limit", "> 0"),
        ('[initial]\nfeet = "anywhere"\n' + GO, "initial.feet", "reference, random"),
        ("[initial]\nfeet = [[0.1, 0.2]]\n" + GO, "initial.feet[0]", "[x, y, z]"),
        ("[initial]\nfeet = [[0.1, 0.2, 0.0]]\n" + GO, "initial.feet", "6 legs"),
        ('[initial]\nfeet = "random"\nseed = -1\n' + GO, "initial.seed", ">= 0"),
        ("[initial]\nsead = 1\n" + GO, "initial.sead", "allowed: feet, seed"),
        ("", "commands", "at least one"),
        ("[[commands]]\nt = 0.5\nradius = inf\n", "commands[0].t", "t = 0"),
        ("[[commands]]\nradius = inf\n", "commands[0].t", "missing"),
        ("[[commands]]\nt = 0\n", "commands[0]", "stop = true"),
        (GO + "[[commands]]\nt = 0.0\nradius = 1\n", "commands[1].t", "increase"),
        (GO + "[[commands]]\nt = 1\ncrab = 0.2\nvx = 0.1\n", "commands[1].crab", "contradicts"),
        (GO + "[[commands]]\nt = 1\nstop = true\nradius = 1\n", "commands[1].radius",
         "stop = true"),
        (GO + "[[commands]]\nt = 1\nvx = 0.1\nmax_speed = 1\n", "commands[1].max_speed",
         "twist"),
        (GO + '[[commands]]\nt = 1\nradius = "wide"\n', "commands[1].radius", "number"),
        (GO + "[[commands]]\nt = 1\nradius = 1\ncrab = inf\n", "commands[1].crab", "finite"),
        (GO + "[[commands]]\nt = 1\nradius = nan\n", "commands[1].radius", "NaN"),
        (GO + "[[commands]]\nt = 1\nradius = 1\nmax_speed = -1\n", "commands[1].max_speed",
         ">= 0"),
        (GO + "[[commands]]\nt = 1\nvx = inf\n", "commands[1].vx", "finite"),
        (GO + "[[commands]]\nt = 1\nradius = 1\nturbo = true\n", "commands[1].turbo",
         "allowed: t, radius"),
        (GO + "[[commands]]\nt = 1\nstop = 1\n", "commands[1].stop", "true or false"),
        ("commands = 3\n", "commands", "[[commands]]"),
        ("terrain = 3\n" + GO, "terrain", "table"),
        ("duration = \n" + GO, "scenario", "invalid TOML"),
    ],
)
def test_errors_name_the_field(text: str, field: str, needle: str) -> None:
    with pytest.raises(ConfigError) as info:
        load_scenario(text if text else "# nothing = here\n")
    assert info.value.field == field, str(info.value)
    assert needle in info.value.message


def test_unknown_top_level_key_lists_all_allowed() -> None:
    with pytest.raises(ScenarioError) as info:
        load_scenario("speed = 1\n" + GO)
    for key in ("duration", "sim", "seed", "control_dt", "robot", "terrain", "controller",
                "mujoco", "initial", "commands"):
        assert key in info.value.message


def test_initial_feet_reference_and_random() -> None:
    robot = builtin_robot("hexapod")
    s = load_scenario(GO)
    np.testing.assert_array_equal(s.initial_feet(robot), robot.references_in_body)

    s = load_scenario('[initial]\nfeet = "random"\nseed = 11\n' + GO)
    feet = s.initial_feet(robot)
    # Independent draw: one (n, 2) array of (u, angle fraction), radius 0.9 R sqrt(u).
    u = np.random.default_rng(11).random((6, 2))
    refs = robot.references_in_body
    for i in range(6):
        r = 0.9 * robot.workspaces.radius[i] * math.sqrt(u[i, 0])
        a = 2 * math.pi * u[i, 1]
        expected = (refs[i, 0] + r * math.cos(a), refs[i, 1] + r * math.sin(a), refs[i, 2])
        np.testing.assert_allclose(feet[i], expected, atol=1e-15)
    offsets = np.hypot(*(feet[:, :2] - refs[:, :2]).T)
    assert np.all(offsets <= 0.9 * robot.workspaces.radius + 1e-12)
    assert np.all(robot.workspaces.contains(feet))
    np.testing.assert_array_equal(feet, s.initial_feet(robot))  # deterministic
    other = load_scenario('[initial]\nfeet = "random"\nseed = 12\n' + GO).initial_feet(robot)
    assert not np.allclose(feet, other)


def test_random_feet_are_spread_over_the_disc() -> None:
    robot = builtin_robot("hexapod")
    offsets = []
    base = load_scenario('[initial]\nfeet = "random"\n' + GO)
    for seed in range(200):
        s = dataclasses.replace(base, initial_seed=seed)
        offsets.append(s.initial_feet(robot)[0, :2] - robot.references_in_body[0, :2])
    r = np.hypot(*np.array(offsets).T) / (0.9 * robot.workspaces.radius[0])
    # Uniform on a disc: P(r < 1/sqrt(2)) = 1/2; 200 samples put the share near 0.5.
    assert 0.38 < np.mean(r < 1 / math.sqrt(2)) < 0.62
    assert r.max() > 0.9


def test_explicit_feet_inside_and_outside() -> None:
    robot = builtin_robot("hexapod")
    refs = robot.references_in_body.copy()
    refs[:, 0] += 0.02
    rows = ", ".join(f"[{x!r}, {y!r}, {z!r}]" for x, y, z in refs.tolist())
    s = load_scenario(f"[initial]\nfeet = [{rows}]\n" + GO)
    np.testing.assert_allclose(s.initial_feet(robot), refs)

    refs[3, 1] -= 0.2
    rows = ", ".join(f"[{x!r}, {y!r}, {z!r}]" for x, y, z in refs.tolist())
    with pytest.raises(ScenarioError) as info:
        load_scenario(f"[initial]\nfeet = [{rows}]\n" + GO)
    assert info.value.field == "initial.feet[3]"
    assert "R3" in info.value.message and "outside its workspace" in info.value.message


def test_initial_foot_over_a_hole_is_refused() -> None:
    text = ('[terrain]\nkind = "forbidden_cells"\ndensity = 0.9\nstart_clear_radius = 0.0\n'
            "seed = 4\n" + GO)
    with pytest.raises(ScenarioError) as info:
        load_scenario(text)
    assert info.value.field.startswith("initial.feet[")
    assert "hole" in info.value.message


def test_robot_path_is_relative_to_the_scenario_file(tmp_path: Path) -> None:
    (tmp_path / "robots").mkdir()
    shutil.copy(EXAMPLES / "hexapod.toml", tmp_path / "robots" / "mine.toml")
    path = tmp_path / "s.toml"
    text = '[robot]\nmodel = "robots/mine.toml"\n' + GO
    path.write_text(text, encoding="utf-8")
    s = load_scenario(path)
    assert s.build_robot() == builtin_robot("hexapod")
    assert s.source == text
    assert s.source_path == str(path)
    bad = tmp_path / "bad.toml"
    bad.write_text('[robot]\nmodel = "robots/none.toml"\n' + GO, encoding="utf-8")
    with pytest.raises(ConfigError, match="no such robot file"):
        load_scenario(bad)


def test_missing_file_and_directory(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="no such file"):
        load_scenario(tmp_path / "none.toml")
    with pytest.raises(ScenarioError, match="no such file"):
        load_scenario(str(tmp_path / "none.toml"))
    with pytest.raises(ScenarioError, match="directory"):
        load_scenario(tmp_path)


def test_scenario_dataclass_validates() -> None:
    s = load_scenario(GO)
    with pytest.raises(ScenarioError, match="duration"):
        Scenario(schedule=s.schedule, duration=0.0)
    with pytest.raises(ScenarioError, match="sim"):
        Scenario(schedule=s.schedule, sim="bullet")
    with pytest.raises(ScenarioError, match="control_dt"):
        Scenario(schedule=s.schedule, duration=0.005)


def test_demo_scenario() -> None:
    s = demo_scenario()
    assert s.source == demo_scenario_text()
    assert s.initial == "random"
    assert s.terrain_kind == "forbidden_cells"
    assert s.terrain_params["base"]["kind"] == "rough"
    c = s.schedule.commands
    assert math.isinf(c[0].radius) and c[0].crab == 0.0  # straight first
    assert any(0 < abs(x.radius) <= 0.5 for x in c)  # a sharp turn
    assert any(math.isinf(x.radius) and abs(x.crab) == pytest.approx(math.pi / 2) for x in c)
    assert any(x.radius == 0.0 for x in c)  # a spot turn
    robot = s.build_robot()
    assert np.all(robot.workspaces.contains(s.initial_feet(robot)))


@pytest.mark.parametrize(
    "path", sorted(p for p in EXAMPLES.glob("*.toml") if "[[commands]]" in p.read_text())
)
def test_example_scenarios_load(path: Path) -> None:
    s = load_scenario(path)
    assert s.schedule.commands


def test_readme_scenario_example_loads() -> None:
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    block = readme.split("## Scenario format", 1)[1].split("```toml\n", 1)[1].split("```", 1)[0]
    s = load_scenario(block)
    assert s.terrain_kind == "forbidden_cells"
    assert len(s.schedule.commands) == 4
    assert s.schedule.commands[3].is_stop
    assert math.copysign(1.0, s.schedule.commands[2].radius) == -1.0


def test_mujoco_timing_is_checked_without_mujoco() -> None:
    with pytest.raises(ConfigError) as info:
        load_scenario('sim = "mujoco"\ncontrol_dt = 0.003\n' + GO)
    assert info.value.field == "control_dt" and "whole multiple" in info.value.message
    with pytest.raises(ConfigError, match=r"mujoco\.physics_dt"):
        load_scenario('sim = "mujoco"\n[mujoco]\nphysics_dt = -1\n' + GO)
    s = load_scenario('sim = "mujoco"\ncontrol_dt = 0.004\n[mujoco]\nphysics_dt = 0.001\n' + GO)
    assert s.mujoco.physics_dt == 0.001


@pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="needs mujoco")
def test_unknown_mujoco_option_is_named() -> None:
    with pytest.raises(ConfigError) as info:
        load_scenario('sim = "mujoco"\n[mujoco]\ngravity = 3\n' + GO)
    assert info.value.field == "mujoco.gravity"
    assert "physics_dt" in info.value.message


@pytest.mark.parametrize("crab", ["90", "-7.0", "1e3"])
def test_crab_outside_two_pi_is_refused_with_a_degrees_hint(crab: str) -> None:
    with pytest.raises(ConfigError) as info:
        load_scenario(f"[[commands]]\nt = 0.0\nradius = inf\ncrab = {crab}\n")
    assert info.value.field == "commands[0].crab"
    assert "[-2 pi, 2 pi]" in info.value.message and "crab_deg" in info.value.message


def test_crab_in_degrees_equals_crab_in_radians() -> None:
    deg = load_scenario("[[commands]]\nt = 0.0\nradius = 2.0\ncrab_deg = 30\n")
    rad = load_scenario(f"[[commands]]\nt = 0.0\nradius = 2.0\ncrab = {math.radians(30)!r}\n")
    assert deg.schedule.commands == rad.schedule.commands
    assert deg.schedule.commands[0].crab == pytest.approx(math.pi / 6, rel=1e-15)
    with pytest.raises(ConfigError) as info:
        load_scenario("[[commands]]\nt = 0.0\nradius = 2.0\ncrab = 0.1\ncrab_deg = 30\n")
    assert info.value.field == "commands[0].crab_deg" and "not both" in info.value.message
    with pytest.raises(ConfigError, match=r"commands\[0\]\.crab_deg: must be a finite number"):
        load_scenario("[[commands]]\nt = 0.0\nradius = 2.0\ncrab_deg = 720\n")
    assert DrivingCommand(crab=2 * math.pi).crab == 2 * math.pi
    with pytest.raises(ConfigError, match="crab"):
        DrivingCommand(crab=7.0)


def test_a_scenario_built_from_a_dict_has_toml_text_that_builds_it_again():
    data = {
        "duration": 3.0,
        "sim": "kinematic",
        "commands": [{"t": 0.0, "radius": float("inf")}, {"t": 1.0, "radius": -0.0}],
        "terrain": {"kind": "forbidden_cells", "density": 0.2, "base": {"kind": "rough"}},
        "controller": {"gait": "tripod_adaptive"},
    }
    built = scenario_from_dict(data)
    again = load_scenario(built.source)
    assert again.schedule == built.schedule  # the clockwise spot turn's -0.0 survives
    assert again.terrain_params == built.terrain_params
    assert again.controller == built.controller and again.duration == 3.0
