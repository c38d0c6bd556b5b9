"""Periodic gaits as the literature defines them: phase tables, flat-ground sweep, the wave
gait's longitudinal margin against its closed form, and the adaptive schedule's wait."""

import itertools
from pathlib import Path

import numpy as np
import pytest

from freegait.controller import ControllerConfig
from freegait.controller.legs import Legs
from freegait.controller.periodic import PeriodicGait, side_positions, wave_offsets
from freegait.controller.periodic_rule import PeriodicStepRule
from freegait.errors import ConfigError
from freegait.metrics import support_margins
from freegait.run import run_episode
from freegait.scenario import load_scenario

RECTANGLE = Path(__file__).parent / "data" / "rectangle_hexapod.toml"
COMMANDS = {
    "straight": "radius = inf",
    "arc": "radius = 0.5",
    "spot": "radius = 0.0",
}


def episode(robot: str, gait: str, command: str, duration: float, extra: str = ""):
    text = (
        f'duration = {duration}\n[robot]\nmodel = "{robot}"\n[controller]\n'
        f'gait = "{gait}"\n{extra}\n[[commands]]\nt = 0.0\n{command}\n'
    )
    scenario = load_scenario(text)
    return scenario, run_episode(scenario, progress=False)


@pytest.mark.parametrize("n", [4, 6, 8])
@pytest.mark.parametrize("beta", [0.75, 0.8, 5 / 6, 0.9, 0.95])
def test_wave_table_lags_and_offsets(n, beta):
    offsets = wave_offsets(n, beta)
    side, position = side_positions(n)
    k = n // 2
    for s in (0, 1):
        legs = [int(np.flatnonzero((side == s) & (position == m))[0]) for m in range(k)]
        for front, behind in itertools.pairwise(legs):
            # A leg lifts as the leg behind it lands: 1 - beta after the leg behind lifted.
            assert (offsets[front] - offsets[behind]) % 1.0 == pytest.approx(1.0 - beta)
    left = np.flatnonzero(side == 0)
    right = [int(np.flatnonzero((side == 1) & (position == position[i]))[0]) for i in left]
    np.testing.assert_allclose((offsets[right] - offsets[left]) % 1.0, 0.5)


def test_ripple_and_tripod_are_wave_family_members():
    np.testing.assert_allclose(PeriodicGait.build("ripple", 6).offsets, wave_offsets(6, 2 / 3))
    np.testing.assert_allclose(PeriodicGait.build("tripod", 6).offsets, wave_offsets(6, 0.5))
    assert PeriodicGait.build("ripple", 8).duty_factor == pytest.approx(0.75)
    assert PeriodicGait.build("wave", 4).duty_factor == pytest.approx(5 / 6)
    assert PeriodicGait.build("wave_adaptive", 8).adaptive


def test_duty_factor_range():
    ControllerConfig(gait="wave_adaptive", duty_factor=0.75)
    for bad in (0.7, 1.0):
        with pytest.raises(ConfigError) as err:
            ControllerConfig(gait="wave", duty_factor=bad)
        assert err.value.field == "controller.duty_factor"
    with pytest.raises(ConfigError):
        ControllerConfig(gait="ripple_adaptive", duty_factor=0.8)


def test_down_at_lift_of_tripod_is_the_other_tripod():
    down = PeriodicGait.build("tripod", 6).down_at_lift()
    np.testing.assert_array_equal(down[0], [False, True, False, True, False, True])
    np.testing.assert_array_equal(down[1], [True, False, True, False, True, False])


SWEEP = [
    (robot, gait, extra)
    for robot in ("hexapod", "octopod")
    for gait in ("tripod", "ripple", "tripod_adaptive", "ripple_adaptive")
    for extra in ("",)
] + [
    (robot, gait, f"duty_factor = {beta}")
    for robot in ("hexapod", "octopod")
    for gait in ("wave", "wave_adaptive")
    for beta in (0.75, 0.85, 0.95)
] + [("quadruped", "wave_adaptive", f"duty_factor = {beta}") for beta in (0.75, 0.85, 0.95)]


@pytest.mark.parametrize("command", list(COMMANDS))
@pytest.mark.parametrize(("robot", "gait", "extra"), SWEEP)
def test_periodic_gaits_never_fall_on_flat_ground(robot, gait, extra, command):
    _, result = episode(robot, gait, COMMANDS[command], 6.0, extra)
    m = result.metrics
    assert m["falls"] == 0
    moved = m["distance_m"] if command != "spot" else abs(m["yaw_change_rad"])
    assert moved > 0.03


@pytest.mark.parametrize("beta", [0.75, 0.8, 0.85])
def test_wave_longitudinal_margin_matches_its_closed_form(beta):
    """On a rectangle, at a constant body speed: S = P/2 + s (4 beta - 3) / (4 beta) - |c|.

    P: pitch of the feet along a side; s: support stroke; c: offset of the stroke's centre
    from the reference (docs/controller.md). The speed limit is set below the gait's own
    speed, so that the body moves at that speed throughout, as the closed form assumes.
    """
    cfg, pitch = ControllerConfig(), 0.12
    # The swing's duration: its nominal time and what the soft landing adds, the 5 mm
    # band above the ground crossed at a quarter of the lift's speed.
    lift_speed = cfg.step_height / (0.25 * cfg.swing_time)
    swing = cfg.swing_time + cfg.landing_band * (
        1.0 / (cfg.landing_speed_factor * lift_speed) - 1.0 / lift_speed
    )
    period = swing / (1.0 - beta)
    probe, result = episode(str(RECTANGLE), "wave", COMMANDS["straight"], 1.0)
    stroke = float(result.log.meta["stroke"])
    speed = 0.9 * stroke / (beta * period)
    scenario, result = episode(
        str(RECTANGLE), "wave", COMMANDS["straight"], 30.0,
        f"duty_factor = {beta}\nspeed = {speed}",
    )
    longitudinal, _, counts = support_margins(result.log, scenario.schedule)
    steady = counts & (result.log.time > 2 * period)
    measured = float(np.min(longitudinal[steady]))
    s = speed * beta * period
    c = stroke / 2 - s / 2
    closed = pitch / 2 + s * (4 * beta - 3) / (4 * beta) - abs(c)
    assert measured == pytest.approx(closed, abs=0.003)
    assert probe.robot_model.endswith("rectangle_hexapod.toml")
    assert result.metrics["falls"] == 0


def _legs(t: float) -> Legs:
    """Every foot down at first; afterwards leg 0 (tripod A) is still searching for ground."""
    legs = Legs(np.zeros((6, 3)))
    legs.stance[0] = t == 0.0
    return legs


def test_adaptive_tripod_waits_for_a_swing_that_cannot_land():
    lags, worth = np.zeros(6), np.ones(6, dtype=bool)
    lifted = {}
    for gait in ("tripod", "tripod_adaptive"):
        rule = PeriodicStepRule(PeriodicGait.build(gait, 6), swing_time=0.4)
        out: list[int] = []
        for t in np.arange(0.0, 1.6, 0.01):
            out += rule.decide(float(t), _legs(float(t)), lags, worth)
        lifted[gait] = out
    # The plain schedule lifts tripod B on the clock; the adaptive one holds it.
    assert {1, 3, 5} <= set(lifted["tripod"])
    assert lifted["tripod_adaptive"] == [0, 2, 4]


def test_adaptive_tripod_survives_forbidden_cells_where_the_plain_one_tips():
    falls = {}
    for gait in ("tripod", "tripod_adaptive"):
        falls[gait] = 0
        for seed in range(4):
            terrain = f'[terrain]\nkind = "forbidden_cells"\ndensity = 0.3\nseed = {seed}'
            _, result = episode("hexapod", gait, COMMANDS["straight"], 10.0, terrain)
            falls[gait] += result.metrics["falls"] > 0
    assert falls["tripod"] > falls["tripod_adaptive"]
