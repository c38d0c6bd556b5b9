"""A run's outputs record the stance the robot walked with."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from freegait.log import EpisodeLog
from freegait.robot import builtin_robot
from freegait.run import run_episode
from freegait.scenario import load_scenario

SCENARIO = """duration = 0.3
[robot]
model = "quadruped"
[[commands]]
t = 0.0
radius = inf
"""


def test_the_log_records_the_robots_stance(tmp_path: Path) -> None:
    result = run_episode(load_scenario(SCENARIO), out_dir=tmp_path, progress=False)
    robot = builtin_robot("quadruped")
    stance = EpisodeLog.load(tmp_path / "log.npz").meta["stance"]
    assert stance == result.log.meta["stance"]
    assert stance["legs"] == list(robot.leg_names)
    assert stance["standing_height"] == robot.standing_height
    np.testing.assert_allclose(stance["references_in_body"], robot.references_in_body, atol=1e-6)
    np.testing.assert_allclose(stance["workspace_radius"], robot.workspaces.radius, atol=1e-6)
