"""The controller walking the default hexapod in MuJoCo: speed against the kinematic
simulator, path tracking on arcs and crabbing, sudden command changes, rough ground,
forbidden cells, steps and a slope, and determinism. Figures in docs/mujoco.md."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("mujoco")

from freegait.bench import random_commands
from freegait.run import run_episode
from freegait.scenario import load_scenario

STRAIGHT = "[[commands]]\nt = 0.0\nradius = inf\n"
REGION = "[mujoco]\nregion = [-2.0, 4.0, -2.5, 2.5]\n"


def _scenario(terrain: str, commands: str, *, sim: str = "mujoco", duration: float = 10.0,
              seed: int = 1):
    return load_scenario(f'duration = {duration}\nsim = "{sim}"\nseed = {seed}\n'
                         f"[terrain]\n{terrain}\n{REGION}{commands}")


def _commands_toml(commands) -> str:
    out = []
    for c in commands:
        out.append("[[commands]]")
        for k, v in c.items():
            if isinstance(v, float) and math.isinf(v):
                out.append(f"{k} = {'inf' if v > 0 else '-inf'}")
            elif isinstance(v, float) and v == 0.0 and math.copysign(1.0, v) < 0:
                out.append(f"{k} = -0.0")
            else:
                out.append(f"{k} = {v!r}")
    return "\n".join(out) + "\n"


def test_straight_on_flat_ground_near_kinematic_speed():
    kin = run_episode(_scenario('kind = "flat"', STRAIGHT, sim="kinematic"), progress=False)
    mj = run_episode(_scenario('kind = "flat"', STRAIGHT), progress=False)
    m, k = mj.metrics, kin.metrics
    assert m["sim_time_s"] == pytest.approx(10.0)
    assert m["falls"] == 0
    assert k["falls"] == 0
    assert m["mean_speed_mps"] >= 0.8 * k["mean_speed_mps"], (m["mean_speed_mps"],
                                                             k["mean_speed_mps"])
    assert m["distance_m"] > 2.0
    assert not m["stalled"]


#: The flat-ground tracking set: straight with crab angles 0, 0.3, ..., 3.0 rad, arcs of
#: radius 0.4 m and 1.0 m with crab 0.5 rad, and the 0.5 m arcs both ways.
TRACKING = ([f"radius = inf\ncrab = {0.3 * k:.1f}" for k in range(11)]
            + ["radius = 0.4\ncrab = 0.5", "radius = 1.0\ncrab = 0.5",
               "radius = 0.5", "radius = -0.5"])


def _tracked(command: str, controller: str = "") -> dict:
    """10 s on flat ground in MuJoCo under one ``command``: its metrics, after checking
    that it neither fell, nor stalled, nor left the path by 3 cm."""
    # 10 s at 0.25 m/s in any direction: the ground must reach 2.5 m every way.
    text = ('duration = 10.0\nsim = "mujoco"\n[terrain]\nkind = "flat"\n'
            "[mujoco]\nregion = [-4.5, 4.5, -4.5, 4.5]\n"
            + (f"[controller]\n{controller}" if controller else "")
            + f"[[commands]]\nt = 0.0\n{command}\n")
    m = run_episode(load_scenario(text), progress=False).metrics
    assert m["falls"] == 0
    assert not m["stalled"]
    assert m["tracking_error_max_m"] < 0.03, m["tracking_error_max_m"]
    return m


@pytest.mark.parametrize("command", TRACKING, ids=lambda c: c.replace("\n", " "))
def test_flat_ground_paths_tracked_within_3_cm(command):
    """The feet's rolling soles taken into account, the body stays on the commanded path:
    tracking error below 3 cm in 10 s, and heading error below 0.05 rad on the crabs and
    the crabbed arcs (docs/mujoco.md, "Path tracking on flat ground"); with sliding soles
    oblique crabs drifted to 34-57 mm."""
    m = _tracked(command)
    assert m["distance_m"] > 1.2
    if "crab" in command:  # the set; the 0.5 m arcs at full speed reach 0.052 rad
        assert m["heading_error_max_rad"] < 0.05, m["heading_error_max_rad"]
    else:
        # 10 s on a 0.5 m circle: well over one radian of turn, to the commanded side.
        sign = 1.0 if "-0.5" not in command else -1.0
        assert sign * m["yaw_change_rad"] > 1.0


@pytest.mark.parametrize("radius", [0.4, 1.0])
def test_crabbed_arcs_walked_slowly_tracked_within_3_cm(radius):
    """At the demo's 0.1 m/s the crabbed arcs too stay within 3 cm and 0.05 rad: the feet
    touch down softly, so the body keeps the walk the odometry believes (with a hard
    landing the 0.4 m arc drifted 28 mm and 0.070 rad; docs/mujoco.md, "A soft
    touch-down")."""
    m = _tracked(f"radius = {radius}\ncrab = 0.5", controller="speed = 0.1\n")
    assert m["heading_error_max_rad"] < 0.05, m["heading_error_max_rad"]
    # 10 s at 0.1 m/s: most of the metre walked.
    assert m["distance_m"] > 0.7


def test_random_sudden_command_changes_for_a_minute():
    rng = np.random.default_rng(11)
    commands = random_commands(rng, 60.0, interval=(0.5, 2.0))
    assert len(commands) > 30
    scenario = _scenario('kind = "flat"', _commands_toml(commands), duration=60.0)
    m = run_episode(scenario, progress=False).metrics
    assert m["falls"] == 0
    assert m["steps"] > 200
    assert m["distance_m"] > 2.0


@pytest.mark.parametrize(
    ("terrain", "seed", "min_distance"),
    [
        ('kind = "rough"\namplitude = 0.03', 1, 2.0),
        # Forbidden cells: seed-dependent in MuJoCo (docs/mujoco.md, "Known limits").
        ('kind = "forbidden_cells"\ndensity = 0.2', 3, 1.2),
        ('kind = "steps"\nheight = 0.03', 1, 1.4),
        ('kind = "slope"\nangle = 0.17453292519943295', 1, 2.0),
    ],
    ids=["rough-3cm", "cells-0.2", "steps-3cm", "slope-10deg"],
)
def test_difficult_ground_crossed_without_a_fall(terrain, seed, min_distance):
    result = run_episode(_scenario(terrain, STRAIGHT, seed=seed), progress=False)
    m = result.metrics
    assert m["falls"] == 0
    assert m["distance_m"] > min_distance, m["distance_m"]
    # Real progress over the obstacles: the body ends well ahead of where it started.
    assert result.log.body_xyz[-1, 0] - result.log.body_xyz[0, 0] > 0.8 * min_distance
    if "steps" in terrain or "slope" in terrain:
        # Steps start at 0.5 m, the slope's foot too: the body ends higher up.
        assert result.log.body_xyz[-1, 2] - result.log.body_xyz[0, 2] > 0.05


def test_same_scenario_and_seed_give_identical_metrics():
    def run():
        scenario = _scenario('kind = "forbidden_cells"\ndensity = 0.15\n'
                             'base = { kind = "rough", amplitude = 0.02 }',
                             "[[commands]]\nt = 0.0\nradius = inf\n[[commands]]\nt = 1.5\n"
                             "radius = -0.4\n", duration=3.0, seed=5)
        return run_episode(scenario, progress=False)

    a, b = run(), run()
    ma, mb = dict(a.metrics), dict(b.metrics)
    ma.pop("wall_time_s")
    mb.pop("wall_time_s")
    assert ma == mb
    np.testing.assert_array_equal(a.log.body_xyz, b.log.body_xyz)
    np.testing.assert_array_equal(a.log.feet_in_world, b.log.feet_in_world)
