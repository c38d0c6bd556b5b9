"""Episodes that cannot progress are flagged: stalls over the whole run, no jitter distance."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from freegait.command import CommandSchedule, DrivingCommand
from freegait.log import EpisodeLog
from freegait.metrics import compute_metrics, success
from freegait.run import run_episode
from freegait.scenario import load_scenario

DATA = Path(__file__).parent / "data"

DENSE = """
duration = 8.0
seed = 3
[terrain]
kind = "forbidden_cells"
cell = 0.05
density = 0.9
seed = 3
[[commands]]
t = 0.0
radius = inf
"""


def test_ground_that_is_nine_tenths_holes_is_a_stall_of_nearly_the_whole_episode() -> None:
    result = run_episode(load_scenario(DENSE), progress=False)
    m = result.metrics
    assert m["falls"] == 0
    assert m["stalled"] is True
    assert m["longest_stall_s"] >= 0.85 * m["sim_time_s"]
    assert m["stall_time_s"] >= m["longest_stall_s"]
    assert m["displacement_m"] < 0.25
    (segment,) = m["segments"]
    assert segment["progress_share"] < 0.1
    assert not success(m)


def quadruped_log(seed: int) -> EpisodeLog:
    """A recorded body path: the built-in quadruped from a random stance (seed 4 or 7) on
    flat ground, kinematic simulator, told to walk straight for 15 s, shuffling in place."""
    with np.load(DATA / "quadruped_jitter.npz") as data:
        xy, yaw = data[f"seed{seed}_body_xy"], data[f"seed{seed}_yaw"]
        initial = data[f"seed{seed}_initial"]
        meta = {"characteristic_length": float(data["characteristic_length"]),
                "speed": float(data["speed"]), "control_dt": float(data["control_dt"]),
                "initial_body_xyz": [float(initial[0]), float(initial[1]), 0.1],
                "initial_body_rpy": [0.0, 0.0, float(initial[2])]}
    T = len(xy)
    body = np.column_stack([xy, np.full(T, 0.1)])
    return EpisodeLog(
        time=meta["control_dt"] * np.arange(1, T + 1), body_xyz=body,
        body_rpy=np.column_stack([np.zeros((T, 2)), yaw]), com_xyz=body,
        feet_in_world=np.zeros((T, 4, 3)), contact=np.ones((T, 4), bool),
        stance=np.ones((T, 4), bool), margin=np.full(T, 0.05), fallen=np.zeros(T, bool),
        violation=np.zeros(T, bool), command_index=np.zeros(T, np.int64),
        steps=np.zeros(T, np.int64), retries=np.zeros(T, np.int64),
        escapes=np.zeros(T, np.int64), escaping=np.zeros(T, bool), meta=meta,
    )


@pytest.mark.parametrize("seed", [4, 7])
def test_a_quadruped_shuffling_in_place_does_not_pass_for_walking(seed: int) -> None:
    log = quadruped_log(seed)
    xy = np.vstack([log.meta["initial_body_xyz"][:2], log.body_xyz[:, :2]])
    path = float(np.sum(np.hypot(*np.diff(xy, axis=0).T)))
    net = float(np.hypot(*(xy[-1] - xy[0])))
    m = compute_metrics(log, CommandSchedule.constant(DrivingCommand()))
    # The raw path is 0.41 m (seed 4) or 1.32 m (seed 7) of sway; the body ends < 5 cm away.
    assert path > 0.4 and net < 0.05
    assert m["displacement_m"] == pytest.approx(net)
    assert m["distance_m"] < 0.06
    assert m["stalled"] is True and m["longest_stall_s"] >= 14.0
