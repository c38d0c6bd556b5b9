"""The imported robots of the examples walk in MuJoCo: the PhantomX from its vendor's URDF
(examples/phantomx.toml) and the MJCF hexapod (examples/mjcf_hexapod.toml), each for its
example's first seconds of straight walking, with the example's own robot and controller."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from freegait.run import run_episode
from freegait.scenario import scenario_from_dict

ROOT = Path(__file__).parents[1]
DURATION_S = 4.0


def _straight_start(example: str) -> dict:
    """The example's scenario cut to its first ``DURATION_S`` seconds (a straight line)."""
    path = ROOT / "examples" / example
    data = tomllib.loads(path.read_text())
    first = data["commands"][0]
    assert first["t"] == 0.0 and math.isinf(first["radius"]) and "crab" not in first
    assert data["commands"][1]["t"] >= DURATION_S
    data["duration"] = DURATION_S
    data["commands"] = [first]
    return data


@pytest.mark.parametrize("example", ["phantomx.toml", "mjcf_hexapod.toml"])
def test_imported_example_walks_straight_in_mujoco(example, request):
    if example == "phantomx.toml":
        request.getfixturevalue("phantomx_urdf")  # fails when the test data is missing
    data = _straight_start(example)
    scenario = scenario_from_dict(data, source_path=ROOT / "examples" / example)
    assert scenario.sim == "mujoco"
    result = run_episode(scenario, progress=False)
    m = result.metrics
    speed = scenario.controller.speed
    assert m["falls"] == 0
    assert not m["stalled"]
    # Settling and the first steps take their time; then it walks near the commanded speed.
    assert m["displacement_m"] >= 0.6 * speed * DURATION_S
    assert m["tracking_error_max_m"] < 0.03
    # Every leg keeps stepping: at least three lift-offs each.
    phase = np.asarray(result.log.phase)
    lifts = ((phase[1:] != 0) & (phase[:-1] == 0)).sum(axis=0)
    assert lifts.min() >= 3, lifts
