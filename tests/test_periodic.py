"""Fixed-phase baselines: the patterns, and walking with them (kinematic simulator)."""

import numpy as np
import pytest

from freegait.controller import ControllerConfig
from freegait.controller.periodic import PeriodicGait
from freegait.errors import ConfigError
from freegait.run import run_episode
from freegait.scenario import load_scenario

STRAIGHT = "[[commands]]\nt = 0.0\nradius = inf\n"


def run(controller: str, duration: float = 8.0, extra: str = ""):
    text = f"duration = {duration}\n[controller]\n{controller}\n{extra}\n{STRAIGHT}"
    return run_episode(load_scenario(text), progress=False)


def test_patterns_for_a_hexapod():
    # Ring order L1 L2 L3 R3 R2 R1.
    tripod = PeriodicGait.build("tripod", 6)
    np.testing.assert_allclose(tripod.offsets, [0, 0.5, 0, 0.5, 0, 0.5])
    assert tripod.duty_factor == 0.5
    wave = PeriodicGait.build("wave", 6)
    assert sorted(np.round(wave.offsets * 6).astype(int)) == list(range(6))
    assert wave.duty_factor == pytest.approx(5 / 6)
    # Rear legs lead on each side: L3 before L2 before L1.
    assert wave.offsets[2] < wave.offsets[1] < wave.offsets[0]
    ripple = PeriodicGait.build("ripple", 6)
    left, right = ripple.offsets[:3], ripple.offsets[3:][::-1]  # front to back
    np.testing.assert_allclose((left - right) % 1.0, 0.5)
    np.testing.assert_allclose(sorted(left), [0, 1 / 3, 2 / 3])
    assert PeriodicGait.build("wave", 6, 0.9).cycle_time(0.4) == pytest.approx(4.0)


def test_gait_configuration_errors():
    with pytest.raises(ConfigError) as err:
        ControllerConfig(gait="gallop")
    assert err.value.field == "controller.gait"
    with pytest.raises(ConfigError) as err:
        ControllerConfig(gait="tripod", duty_factor=0.7)
    assert err.value.field == "controller.duty_factor"
    with pytest.raises(ConfigError):
        ControllerConfig(gait="wave", duty_factor=1.0)
    with pytest.raises(ConfigError):
        PeriodicGait.build("tripod", 4)


def swinging(log):
    return [np.flatnonzero(~row) for row in log.stance]


def test_periodic_tripod_swings_tripods():
    log = run('gait = "tripod"').log
    sets = {tuple(s) for s in swinging(log) if len(s)}
    assert sets == {(0, 2, 4), (1, 3, 5)}


def test_wave_lifts_one_leg_at_a_time():
    result = run('gait = "wave"', duration=10.0)
    assert max(len(s) for s in swinging(result.log)) == 1
    assert result.metrics["duty_factor"] > 0.8
    assert result.metrics["falls"] == 0 and result.metrics["distance_m"] > 0.3


def test_ripple_never_lifts_two_legs_of_a_side():
    result = run('gait = "ripple"', duration=10.0)
    for s in swinging(result.log):
        sides = [0 if i < 3 else 1 for i in s]
        assert len(sides) == len(set(sides))
    assert result.metrics["falls"] == 0 and result.metrics["distance_m"] > 0.5


def test_free_gait_at_least_nine_tenths_of_periodic_tripod_on_flat_ground():
    free = run('gait = "free"', duration=10.0).metrics
    tripod = run('gait = "tripod"', duration=10.0).metrics
    assert free["mean_speed_mps"] >= 0.9 * tripod["mean_speed_mps"]


def test_free_gait_gets_through_forbidden_cells_where_the_periodic_tripod_tips():
    """The paper's claim in miniature (docs/results.md has the 30-terrain study)."""

    def successes(gait: str) -> int:
        ok = 0
        for seed in range(4):
            terrain = f'[terrain]\nkind = "forbidden_cells"\ndensity = 0.3\nseed = {seed}'
            m = run(f'gait = "{gait}"', duration=10.0, extra=terrain).metrics
            ok += m["falls"] == 0 and not m["stalled"] and m["distance_m"] >= 0.5
        return ok

    assert successes("free") > successes("tripod")
