"""The live core without a display: key -> command, pacing on a fake clock, the live loop,
and a recorded drive replayed by ``freegait run``."""

from __future__ import annotations

import json
import math
import threading

import numpy as np
import pytest

from freegait.command import DrivingCommand
from freegait.controller import ControllerConfig
from freegait.errors import ConfigError
from freegait.live.commands import (
    ACTIONS,
    DEFAULT_LEVEL,
    WEB_KEYS,
    CommandSource,
    TwistLimits,
    describe_command,
    twist_limits,
)
from freegait.live.loop import LiveLoop
from freegait.live.pacing import Pacer
from freegait.live.recording import command_table, write_recording
from freegait.live.session import LiveSession
from freegait.robot import builtin_robot
from freegait.run import run_episode
from freegait.scenario import load_scenario

LIMITS = TwistLimits(speed=0.4, yaw_rate=2.0)

ROUGH = """
sim = "kinematic"
[terrain]
kind = "rough"
amplitude = 0.02
[initial]
feet = "random"
seed = 3
[[commands]]
t = 0.0
stop = true
"""


# ---- command source -----------------------------------------------------------------------
def test_every_web_key_names_an_action():
    assert set(WEB_KEYS.values()) <= set(ACTIONS)
    assert set(ACTIONS) <= set(WEB_KEYS.values())  # every action has a key


def test_forward_then_faster_and_slower_scale_the_speed():
    source = CommandSource(LIMITS)
    source.apply("forward")
    assert source.twist() == pytest.approx((DEFAULT_LEVEL * 0.4, 0.0, 0.0))
    for _ in range(5):
        source.apply("faster")
    assert source.level == 1.0 and source.twist()[0] == pytest.approx(0.4)
    for _ in range(9):
        source.apply("slower")
    assert source.level == 0.25 and source.twist()[0] == pytest.approx(0.1)


def test_opposite_key_brings_a_direction_back_to_zero_first():
    source = CommandSource(LIMITS)
    source.apply("forward")
    source.apply("back")
    assert source.forward == 0.0
    source.apply("back")
    assert source.forward == -1.0
    source.apply("left")
    source.apply("right")
    assert source.turn == 0.0


def test_arc_and_crab_give_the_paper_command():
    source = CommandSource(LIMITS, level=1.0)
    source.apply("forward")
    source.apply("left")
    cmd = source.command()
    # r = |v| / wz with |v| = 0.4 m/s and wz = 2 rad/s, turning left; no crab.
    assert cmd.radius == pytest.approx(0.2) and cmd.crab == 0.0
    source.apply("left")  # again: stays left
    source.apply("crab_left")
    vx, vy, _ = source.twist()
    # The planar speed stays within the limit on the diagonal.
    assert math.hypot(vx, vy) == pytest.approx(0.4)
    assert source.command().crab == pytest.approx(math.pi / 4)


def test_spot_turn_and_stop():
    source = CommandSource(LIMITS)
    source.apply("forward")
    source.apply("spot_right")
    cmd = source.command()
    assert cmd.radius == 0.0 and math.copysign(1.0, cmd.radius) < 0  # -0.0: clockwise
    assert source.twist()[:2] == (0.0, 0.0)
    source.apply("stop")
    assert source.command().is_stop
    with pytest.raises(ConfigError, match="action"):
        source.apply("jump")


def test_twist_limits_are_what_the_controller_can_follow():
    robot = builtin_robot("hexapod")
    config = ControllerConfig(speed=0.3)
    limits = twist_limits(robot, config)
    length = robot.characteristic_length
    spot = DrivingCommand.from_twist(0.0, 0.0, limits.yaw_rate)
    straight = DrivingCommand.from_twist(limits.speed, 0.0, 0.0)
    # At the limits the caps equal the controller's own largest progress rate.
    assert spot.progress_rate_limit(length, config.speed) == pytest.approx(config.speed)
    assert straight.progress_rate_limit(length, config.speed) == pytest.approx(config.speed)


def test_describe_command():
    assert describe_command(DrivingCommand.stop()) == "stop"
    assert describe_command(DrivingCommand(radius=0.0)) == "spot turn left"
    assert describe_command(DrivingCommand(radius=-0.0)) == "spot turn right"
    text = describe_command(DrivingCommand.from_twist(0.2, 0.0, 0.5))
    assert "radius +0.40 m" in text and "0.20 m/s" in text


def test_command_table_round_trips_through_a_scenario():
    for cmd in (DrivingCommand.stop(), DrivingCommand(radius=-0.0),
                DrivingCommand.from_twist(0.1, -0.05, 0.3), DrivingCommand(math.inf, 0.2)):
        table = command_table(0.0, cmd)
        body = "\n".join(f"{k} = {_toml(v)}" for k, v in table.items())
        parsed = load_scenario(f"[[commands]]\n{body}\n").schedule.commands[0]
        assert parsed == cmd
        assert math.copysign(1.0, parsed.radius) == math.copysign(1.0, cmd.radius)


def _toml(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return repr(value)


# ---- pacing -------------------------------------------------------------------------------
class FakeClock:
    def __init__(self) -> None:
        self.now = 100.0
        self.slept: list[float] = []

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.slept.append(seconds)
        self.now += seconds


def test_pacer_holds_simulated_time_to_the_wall_clock():
    clock = FakeClock()
    pacer = Pacer(clock=clock, sleep=clock.sleep)
    pacer.anchor(0.0)
    for k in range(1, 11):
        clock.now += 0.002  # the tick itself costs 2 ms of wall time
        pacer.wait(k * 0.01)
    assert clock.now == pytest.approx(100.1)
    assert clock.slept == pytest.approx([0.008] * 10)
    assert not pacer.lagging


def test_pacer_rate_and_lag():
    clock = FakeClock()
    pacer = Pacer(rate=2.0, max_lag=0.1, clock=clock, sleep=clock.sleep)
    pacer.anchor(0.0)
    pacer.wait(1.0)
    assert clock.now == pytest.approx(100.5)  # twice real time
    clock.now += 1.0  # a slow tick: far behind
    assert pacer.wait(1.01) == 0.0 and pacer.lagging
    pacer.wait(1.03)  # re-anchored at the slow tick: no burst to catch up
    assert clock.slept[-1] == pytest.approx(0.01)
    with pytest.raises(ConfigError, match="rate"):
        Pacer(rate=0.0)


# ---- the loop -----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def scenario():
    return load_scenario(ROUGH)


def test_pause_single_step_and_reset(scenario):
    loop = LiveLoop(LiveSession(scenario))
    assert loop.advance() and loop.session.ticks == 1
    loop.press("pause")
    assert not loop.advance() and loop.session.ticks == 1
    loop.press("step")
    loop.press("step")
    assert loop.advance() and loop.advance() and not loop.advance()
    assert loop.session.ticks == 3 and loop.paused
    loop.press("pause")
    loop.press("forward")
    for _ in range(5):
        loop.advance()
    assert loop.session.ticks == 8 and loop.session.command.max_speed > 0
    loop.press("reset")
    loop.advance()
    assert loop.session.ticks == 1 and loop.session.command.is_stop and loop.resets == 1
    with pytest.raises(ConfigError, match="action"):
        loop.press("fly")


def test_run_is_paced_and_stops(scenario):
    clock = FakeClock()
    loop = LiveLoop(LiveSession(scenario), Pacer(clock=clock, sleep=clock.sleep))
    start = clock.now
    loop.run(threading.Event(), max_ticks=50)
    assert loop.session.ticks == 50
    assert clock.now - start == pytest.approx(0.5)  # 50 ticks of 10 ms, on the fake clock


def test_snapshot_is_json_and_shows_the_robot(scenario):
    loop = LiveLoop(LiveSession(scenario))
    loop.press("forward")
    for _ in range(150):
        loop.advance()
    snap = json.loads(json.dumps(loop.snapshot()))
    n = loop.session.robot.n_legs
    assert np.array(snap["legs"]).shape == (n, 4, 3)
    # The feet drawn are the simulator's feet.
    assert np.allclose(np.array(snap["legs"])[:, 3], loop.session.truth.feet_in_world, atol=1e-3)
    support = np.array(snap["support"])
    assert len(support) >= 3
    # The support polygon's corners are feet in contact.
    feet = loop.session.truth.feet_in_world
    for corner in support:
        assert np.min(np.linalg.norm(feet[:, :2] - corner[:2], axis=1)) < 1e-3
    assert snap["distance_m"] > 0.05 and snap["falls"] == 0 and not snap["stalled"]
    scene = json.loads(json.dumps(loop.scene()))
    t = scene["terrain"]
    assert len(t["heights"]) == t["nx"] * t["ny"]


def test_stall_is_reported_when_a_moving_command_does_not_move(scenario):
    session = LiveSession(scenario)
    for _ in range(420):
        session.step(DrivingCommand.stop())
    assert not session.stalled()  # standing still on a stop is no stall
    crawl = DrivingCommand(radius=math.inf, crab=0.0, max_speed=1e-4)  # 0.4 mm in 4 s
    for _ in range(200):
        session.step(crawl)
    assert not session.stalled()  # the window still holds the stop
    for _ in range(220):
        session.step(crawl)
    assert session.stalled()
    walk = DrivingCommand.from_twist(0.2, 0.0, 0.0)
    for _ in range(420):
        session.step(walk)
    assert not session.stalled()


def test_recorded_drive_replays_to_the_same_end_pose(scenario, tmp_path):
    loop = LiveLoop(LiveSession(scenario))
    plan = {10: "forward", 120: "left", 220: "crab_right", 260: "faster", 330: "spot_right",
            400: "back", 470: "stop"}
    for tick in range(500):
        if tick in plan:
            loop.press(plan[tick])
        if tick == 300:  # a pause costs no simulated time
            loop.press("pause")
            assert not loop.advance()
            loop.press("pause")
        loop.advance()
    files = write_recording(loop.session, tmp_path)
    assert {"scenario.toml", "metrics.json", "log.npz", "report.html"} <= set(files)
    replay = run_episode(load_scenario(tmp_path / "scenario.toml"), progress=False)
    end = loop.session.truth.body_to_world
    assert replay.log.n_ticks == 500
    assert np.linalg.norm(replay.log.body_xyz[-1] - end[:3, 3]) < 1e-3
    assert np.max(np.abs(replay.log.body_xyz - loop.session.result().log.body_xyz)) < 1e-3
    assert len(replay.scenario.schedule.commands) == len(loop.session.changes) == 8
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert metrics["distance_m"] == pytest.approx(replay.metrics["distance_m"], abs=1e-3)


def test_a_reset_starts_the_recording_afresh(scenario, tmp_path):
    loop = LiveLoop(LiveSession(scenario))
    loop.press("forward")
    for _ in range(120):
        loop.advance()
    loop.press("reset")
    loop.press("crab_left")
    for _ in range(150):
        loop.advance()
    write_recording(loop.session, tmp_path)
    replay = run_episode(load_scenario(tmp_path / "scenario.toml"), progress=False)
    assert replay.log.n_ticks == 150
    end = loop.session.truth.body_to_world[:3, 3]
    assert np.linalg.norm(replay.log.body_xyz[-1] - end) < 1e-3
    assert end[1] > 0.02  # it crabbed left after the reset


def test_measured_speed_is_the_distance_over_the_last_second(scenario):
    session = LiveSession(scenario)
    command = DrivingCommand.from_twist(0.2, 0.0, 0.0)
    xy = []
    for _ in range(300):
        xy.append(session.step(command).body_to_world[:2, 3].copy())
    expected = float(np.hypot(*(xy[-1] - xy[-101]))) / 1.0
    assert session.speed() == pytest.approx(expected, rel=1e-9)
    assert 0.1 < session.speed() < 0.2 * 1.01  # walking, at about the commanded cap
