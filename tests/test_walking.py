"""What the controller must show on the kinematic simulator (issue: the free-gait controller)."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from freegait.run import run_episode
from freegait.scenario import load_scenario

TRIPODS = ({"L1", "L3", "R2"}, {"L2", "R3", "R1"})


def scenario(body: str, **top: object):
    head = "\n".join(
        f"{k} = {v!r}" if not isinstance(v, str) else f'{k} = "{v}"' for k, v in top.items()
    )
    return load_scenario(head + "\n" + body)


def run(body: str, **top: object):
    return run_episode(scenario(body, **top), progress=False)


STRAIGHT = """
[[commands]]
t = 0.0
radius = inf
crab = 0.0
"""


def test_controller_never_reads_terrain_or_simulator():
    root = Path(__file__).resolve().parents[1] / "src" / "freegait" / "controller"
    for path in root.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for name in names:
                assert not name.startswith(("freegait.terrain", "freegait.sim", "freegait.run")), (
                    f"{path.name} imports {name}"
                )


def test_tripod_emerges_on_flat_ground_at_tripod_speed():
    result = run(STRAIGHT, duration=10.0)
    log, m = result.log, result.metrics
    names = log.meta["leg_names"]
    settled = log.time >= 2.0
    swinging_sets = {
        frozenset(n for n, s in zip(names, row, strict=True) if not s)
        for row in log.stance[settled]
    }
    swinging_sets.discard(frozenset())
    # Every set of legs in the air is (part of) one of the two tripods, and both occur.
    assert all(any(s <= t for t in TRIPODS) for s in swinging_sets), swinging_sets
    assert any(s == frozenset(TRIPODS[0]) for s in swinging_sets)
    assert any(s == frozenset(TRIPODS[1]) for s in swinging_sets)
    assert m["duty_factor"] == pytest.approx(0.5, abs=0.03)
    # Speed over the settled part against the theoretical tripod speed (stroke / swing time).
    xy = log.body_xyz[settled, :2]
    speed = np.hypot(*(xy[-1] - xy[0])) / (log.time[settled][-1] - log.time[settled][0])
    tripod = log.meta["stroke"] / log.meta["swing_time"]
    assert speed / tripod >= 0.9
    assert m["falls"] == 0 and m["workspace_violations"] == 0


@pytest.mark.parametrize("chunk", range(10))
def test_random_initial_stances_walk(chunk):
    for seed in range(chunk * 10, chunk * 10 + 10):
        body = STRAIGHT + f'\n[initial]\nfeet = "random"\nseed = {seed}\n'
        m = run(body, duration=6.0).metrics
        assert m["falls"] == 0, seed
        assert m["workspace_violations"] == 0, seed
        # Every stance starts walking: 0.3 m of net progress within 6 s.
        assert m["displacement_m"] > 0.3, (seed, m["displacement_m"])


MIXED = """
[[commands]]
t = 0.0
radius = 0.5
[[commands]]
t = 3.0
radius = inf
crab = 1.5707963267948966
[[commands]]
t = 6.0
radius = 0.0
[[commands]]
t = 8.0
radius = -0.8
crab = 0.5
[[commands]]
t = 11.0
vx = 0.1
vy = -0.05
wz = 0.2
"""


@pytest.mark.parametrize(
    "commands",
    [
        "[[commands]]\nt = 0.0\nradius = 0.5\n",
        "[[commands]]\nt = 0.0\nradius = -0.5\n",
        "[[commands]]\nt = 0.0\nradius = inf\ncrab = 1.5707963267948966\n",
        "[[commands]]\nt = 0.0\nradius = 0.0\n",
        "[[commands]]\nt = 0.0\nradius = -0.0\n",
        MIXED,
    ],
    ids=["arc-left", "arc-right", "crab", "spot-ccw", "spot-cw", "mixed"],
)
def test_trajectory_balance_tracks_commands(commands):
    m = run(commands, duration=14.0).metrics
    assert m["tracking_error_max_m"] < 0.01
    assert m["falls"] == 0 and m["workspace_violations"] == 0
    assert m["distance_m"] > 0.5 or abs(m["yaw_change_rad"]) > 2.0


def test_sudden_command_changes_for_a_minute():
    rng = np.random.default_rng(11)
    t, lines = 0.0, []
    while t < 60.0:
        kind = rng.integers(4)
        crab = rng.uniform(-math.pi, math.pi)
        radius = {
            0: "inf",
            1: repr(float(rng.uniform(0.2, 2.0) * rng.choice([-1, 1]))),
            2: "0.0",
            3: "-0.0",
        }[int(kind)]
        lines.append(f"[[commands]]\nt = {t!r}\nradius = {radius}\ncrab = {crab!r}\n")
        t = round(t + float(rng.uniform(0.5, 2.0)), 3)
    m = run("".join(lines), duration=60.0).metrics
    assert m["commands"] == len(lines)
    assert m["falls"] == 0
    assert m["workspace_violations"] == 0
    assert m["min_stability_margin_m"] > 0.0
    assert m["steps"] > 100


def test_forbidden_cells_progress_with_retries():
    body = (
        STRAIGHT + '\n[terrain]\nkind = "forbidden_cells"\ndensity = 0.3\ncell = 0.04\nseed = 3\n'
    )
    m = run(body, duration=15.0).metrics
    assert m["falls"] == 0
    assert m["foothold_retries"] > 0
    assert m["distance_m"] > 1.0
    assert not m["stalled"]


def test_no_footholds_ahead_stops_standing():
    # Past the solid start disc almost every cell is a hole: the robot must stop, not fall.
    body = (
        STRAIGHT + '\n[terrain]\nkind = "forbidden_cells"\ndensity = 0.99\ncell = 0.04\nseed = 1\n'
    )
    m = run(body, duration=12.0).metrics
    assert m["falls"] == 0
    assert m["stalled"]
    assert m["min_stability_margin_m"] > 0.0


def test_delay_raises_duty_factor_and_margin_and_lowers_speed():
    fast = run(STRAIGHT, duration=8.0).metrics
    slow = run(STRAIGHT + "\n[controller]\nduty_delay = 0.2\n", duration=8.0).metrics
    assert slow["duty_factor"] > fast["duty_factor"] + 0.05
    assert slow["mean_stability_margin_m"] > fast["mean_stability_margin_m"]
    assert slow["mean_speed_mps"] < fast["mean_speed_mps"]


def test_same_scenario_same_metrics():
    body = (
        MIXED
        + '\n[terrain]\nkind = "rough"\namplitude = 0.03\nseed = 2\n[initial]\nfeet = "random"\n'
    )
    a = run(body, duration=6.0, seed=4).metrics
    b = run(body, duration=6.0, seed=4).metrics
    a.pop("wall_time_s")
    b.pop("wall_time_s")
    assert a == b


@pytest.mark.parametrize("robot", ["octopod", "quadruped"])
def test_other_robots_walk(robot):
    body = STRAIGHT + f'\n[robot]\nmodel = "{robot}"\n'
    m = run(body, duration=8.0).metrics
    assert m["falls"] == 0 and m["workspace_violations"] == 0
    # Four legs crawl one at a time with an unloading sway: slower than six or eight.
    assert m["distance_m"] > (0.15 if robot == "quadruped" else 1.0)


@pytest.mark.parametrize("kind", ["rough", "steps", "slope", "stepping_stones"])
def test_rough_terrains_crossed(kind):
    body = STRAIGHT + f'\n[terrain]\nkind = "{kind}"\n'
    m = run(body, duration=10.0).metrics
    assert m["falls"] == 0
    # Stepping stones leave 44 % of the ground to stand on: many footholds are searched for,
    # and a foot that went down between stones is held where it is on the ground (in physics
    # it must not be dragged against a hole's wall), which costs a third of the distance here
    # (0.40 m in 10 s; 0.65 m without the hold, which falls twice as often in MuJoCo).
    assert m["distance_m"] > (0.35 if kind == "stepping_stones" else 1.5)


def test_a_spot_turn_reversed_turns_back():
    """Counter-clockwise, then clockwise (radius -0.0): the second command is planned anew."""
    result = run('''
[[commands]]
t = 0.0
radius = 0.0
[[commands]]
t = 3.0
radius = -0.0
''', duration=6.0)
    yaw = np.unwrap(result.log.body_rpy[:, 2])
    half = int(np.searchsorted(result.log.time, 3.0))
    assert yaw[half] - yaw[0] > 0.3
    assert yaw[-1] - yaw[half] < -0.3
