"""Stalls, jitter-free distance and per-command progress on logs with closed-form answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from freegait.command import CommandSchedule, DrivingCommand
from freegait.log import event_array
from freegait.metrics import compute_metrics, longest_swing_s, progress_ratios, success
from freegait.progress import (
    DISTANCE_STEP_M,
    STALL_PROGRESS_M,
    STALL_WINDOW_S,
    resampled_length,
)
from test_metrics import DT, L, follow, make_log

STRAIGHT = CommandSchedule.constant(DrivingCommand())


def walk_stand_walk(speed: float, walk1: float, stand: float, walk2: float) -> np.ndarray:
    """x [m] per tick of a body walking at ``speed``, standing, then walking again."""
    t = DT * np.arange(1, round((walk1 + stand + walk2) / DT) + 1)
    x = speed * (np.minimum(t, walk1) + np.clip(t - walk1 - stand, 0.0, None))
    return np.column_stack([x, np.zeros_like(x)])


def test_a_pause_is_a_stall_of_its_length_plus_the_slow_window_edges() -> None:
    # Walk 3 s at 0.3 m/s, stand 6 s, walk 1 s. A 4 s window starting at a progresses
    # 0.3 (3 - a) before the pause and 0.3 (a + 4 - 9) after it: below 5 cm for
    # a in (3 - 1/6, 5 + 1/6), so the stalled windows cover 6 + 2/6 s.
    speed = 0.3
    m = compute_metrics(make_log(walk_stand_walk(speed, 3.0, 6.0, 1.0), np.zeros(1000)),
                        STRAIGHT)
    expected = 6.0 + 2 * STALL_PROGRESS_M / speed
    assert STALL_WINDOW_S == 4.0 and STALL_PROGRESS_M == 0.05
    assert m["longest_stall_s"] == pytest.approx(expected, abs=1.5 * DT)
    assert m["stall_time_s"] == pytest.approx(expected, abs=1.5 * DT)
    assert m["stalled"] is True
    assert m["displacement_m"] == pytest.approx(speed * 4.0)


def test_a_pause_shorter_than_the_window_is_no_stall() -> None:
    m = compute_metrics(make_log(walk_stand_walk(0.3, 3.0, 3.5, 3.5), np.zeros(1000)),
                        STRAIGHT)
    assert (m["stall_time_s"], m["longest_stall_s"], m["stalled"]) == (0.0, 0.0, False)


def test_two_pauses_add_up_but_only_the_longest_counts_for_stalled() -> None:
    # Two pauses of 4.5 s, each a stall of 4.5 + 2/6 s (edges as above).
    x1 = walk_stand_walk(0.3, 2.0, 4.5, 2.0)
    x2 = walk_stand_walk(0.3, 0.0, 4.5, 2.0)[:, 0] + x1[-1, 0]
    xy = np.vstack([x1, np.column_stack([x2, np.zeros_like(x2)])])
    m = compute_metrics(make_log(xy, np.zeros(len(xy))), STRAIGHT)
    one = 4.5 + 2 * STALL_PROGRESS_M / 0.3
    assert m["longest_stall_s"] == pytest.approx(one, abs=1.5 * DT)
    assert m["stall_time_s"] == pytest.approx(2 * one, abs=3 * DT)


@pytest.mark.parametrize(("yaw_rate", "stalled"), [(0.1, False), (0.04, True)])
def test_turning_on_the_spot_is_progress(yaw_rate: float, stalled: bool) -> None:
    # L |dyaw| over 4 s: 0.25 * 0.4 = 0.10 m (moving) or 0.25 * 0.16 = 0.04 m (stalled).
    t = DT * np.arange(1, 1001)
    m = compute_metrics(make_log(np.zeros((1000, 2)), yaw_rate * t),
                        CommandSchedule.constant(DrivingCommand(0.0)))
    assert m["stalled"] is stalled
    assert m["longest_stall_s"] == pytest.approx(10.0 if stalled else 0.0)


def test_a_stop_at_the_end_does_not_hide_a_stall_before_it() -> None:
    # 9 s standing under a straight command, then 1 s of stop: the 9 s are a stall.
    idx = np.r_[np.zeros(900), np.ones(100)].astype(np.int64)
    schedule = CommandSchedule((0.0, 9.0), (DrivingCommand(), DrivingCommand.stop()))
    m = compute_metrics(make_log(np.zeros((1000, 2)), np.zeros(1000), idx), schedule)
    assert m["longest_stall_s"] == pytest.approx(9.0)
    assert m["stall_time_s"] == pytest.approx(9.0)
    assert m["stalled"] is True
    # Standing still under stops and zero caps is never a stall.
    capped = DrivingCommand(math.inf, 0.0, max_speed=0.0)
    schedule = CommandSchedule((0.0, 5.0), (DrivingCommand.stop(), capped))
    idx = np.r_[np.zeros(500), np.ones(500)].astype(np.int64)
    m = compute_metrics(make_log(np.zeros((1000, 2)), np.zeros(1000), idx), schedule)
    assert (m["stall_time_s"], m["stalled"]) == (0.0, False)


@pytest.mark.parametrize(("moving_s", "stalled"), [(2.0, False), (3.5, True)])
def test_a_moving_command_shorter_than_the_window_is_judged_whole(moving_s: float,
                                                                  stalled: bool) -> None:
    n = round(moving_s / DT)
    idx = np.r_[np.zeros(200), np.ones(n), np.zeros(200)].astype(np.int64)
    schedule = CommandSchedule((0.0, 2.0, 2.0 + moving_s),
                               (DrivingCommand.stop(), DrivingCommand(), DrivingCommand.stop()))
    T = len(idx)
    m = compute_metrics(make_log(np.zeros((T, 2)), np.zeros(T), idx), schedule)
    assert m["longest_stall_s"] == pytest.approx(moving_s)
    assert m["stalled"] is stalled
    # Moving at 2 cm/s (above 5 cm per 4 s, scaled to the segment) is no stall.
    x = np.r_[np.zeros(200), 0.02 * DT * np.arange(1, n + 1), np.full(200, 0.02 * moving_s)]
    m = compute_metrics(make_log(np.column_stack([x, np.zeros(T)]), np.zeros(T), idx),
                        schedule)
    assert m["stall_time_s"] == 0.0


def test_forward_then_back_under_two_commands_is_movement() -> None:
    # 2 s forward and 2 s back at 0.1 m/s, repeatedly: every 4 s window ends near where it
    # started, but sums 0.4 m of progress over its command pieces.
    period = np.r_[0.1 * DT * np.arange(1, 201), 0.2 - 0.1 * DT * np.arange(1, 201)]
    x = np.tile(period, 3)
    times = tuple(2.0 * k for k in range(6))
    schedule = CommandSchedule(times, (DrivingCommand(), DrivingCommand(math.inf, math.pi)) * 3)
    idx = np.repeat(np.arange(6), 200)
    m = compute_metrics(make_log(np.column_stack([x, np.zeros(1200)]), np.zeros(1200), idx),
                        schedule)
    assert m["stall_time_s"] == 0.0
    assert m["displacement_m"] == pytest.approx(0.0, abs=1e-12)
    # The same motion under one command is a stall: nothing was achieved in any window.
    one = compute_metrics(make_log(np.column_stack([x, np.zeros(1200)]), np.zeros(1200)),
                          STRAIGHT)
    assert one["stalled"] is True and one["longest_stall_s"] == pytest.approx(12.0)


def test_jitter_in_place_is_neither_distance_nor_movement() -> None:
    # Standing with a 1 cm (peak to peak) shiver at 5 Hz: the path length is 1 m, the
    # resampled path's length only the final 3.09 mm offset, and the robot is stalled.
    t = DT * np.arange(1, 1001)
    xy = np.column_stack([0.005 * np.sin(2 * np.pi * 5 * t + 0.3), 0.005 * np.cos(7 * t)])
    raw = float(np.sum(np.hypot(*np.diff(np.vstack([[0.0, 0.0], xy]), axis=0).T)))
    m = compute_metrics(make_log(xy, np.zeros(1000)), STRAIGHT)
    assert raw > 1.0
    assert m["distance_m"] == pytest.approx(float(np.hypot(*xy[-1])), abs=1e-12)
    assert m["displacement_m"] == pytest.approx(float(np.hypot(*xy[-1])), abs=1e-12)
    assert m["stalled"] is True and m["longest_stall_s"] == pytest.approx(10.0)
    assert m["mean_speed_mps"] < 1e-3


def test_walking_with_sway_counts_the_walk_not_the_sway() -> None:
    # 0.2 m/s ahead with +-5 mm of sideways sway at 3 Hz: the path is 5 % longer than the
    # walk; the resampled length stays within 0.5 % of the 2 m walked.
    t = DT * np.arange(1, 1001)
    xy = np.column_stack([0.2 * t, 0.005 * np.sin(2 * np.pi * 3 * t)])
    raw = float(np.sum(np.hypot(*np.diff(np.vstack([[0.0, 0.0], xy]), axis=0).T)))
    m = compute_metrics(make_log(xy, np.zeros(1000)), STRAIGHT)
    assert raw > 1.05 * 2.0
    assert m["distance_m"] == pytest.approx(2.0, rel=0.005)
    assert m["stalled"] is False


def test_resampled_length_of_a_polygon() -> None:
    # Corners every 10 cm on a square of side 0.3 m, walked once: vertices fall on the
    # corners (multiples of the 5 cm step), so the length is the perimeter.
    side = np.linspace(0.0, 0.3, 301)
    square = np.vstack([
        np.column_stack([side, np.zeros(301)]), np.column_stack([np.full(301, 0.3), side]),
        np.column_stack([side[::-1], np.full(301, 0.3)]), np.column_stack([np.zeros(301),
                                                                           side[::-1]]),
    ])
    assert resampled_length(square) == pytest.approx(1.2, abs=1e-9)
    assert resampled_length(square[:1]) == 0.0
    # Back and forth by less than the step: only the final offset.
    zigzag = np.column_stack([np.tile([0.0, 0.04], 50), np.zeros(100)])
    assert resampled_length(zigzag) == pytest.approx(0.04)
    assert DISTANCE_STEP_M == 0.05


def _segment_log(pairs, rates, n_ticks):
    """Poses following each (command, progress rate [m/s]) for ``n_ticks`` ticks each."""
    pose, xy, yaw, idx = (0.0, 0.0, 0.0), [], [], []
    for k, ((cmd, rate), n) in enumerate(zip(zip(pairs, rates, strict=True), n_ticks,
                                             strict=True)):
        if rate > 0:
            p, a = follow(cmd, n, rate * DT, pose)
        else:
            p, a = np.repeat(np.array(pose[:2])[None], n, axis=0), np.full(n, pose[2])
        xy.append(p)
        yaw.append(a)
        idx.append(np.full(n, k))
        pose = (*p[-1], a[-1])
    return np.vstack(xy), np.concatenate(yaw), np.concatenate(idx).astype(np.int64)


def test_segments_ask_the_rate_limit_times_the_duration() -> None:
    # Controller speed 0.3 m/s of progress. Straight: asked 0.9 m in 3 s, walked at
    # 0.2 m/s -> share 2/3. Arc r = -0.4 followed exactly at half the rate -> share 1/2.
    # Spot turn at the full rate -> share 1. A twist capped at 0.1 m/s, walked at
    # 0.05 m/s -> share 1/2. A stop asks for nothing.
    arc, spot = DrivingCommand(-0.4), DrivingCommand(0.0)
    capped = DrivingCommand.from_twist(0.1, 0.0, 0.0)
    cmds = (DrivingCommand(), arc, spot, capped, DrivingCommand.stop())
    xy, yaw, idx = _segment_log(cmds, (0.2, 0.15, 0.3, 0.05, 0.0), (300, 200, 200, 200, 100))
    schedule = CommandSchedule((0.0, 3.0, 5.0, 7.0, 9.0), cmds)
    m = compute_metrics(make_log(xy, yaw, idx), schedule)
    seg = m["segments"]
    assert [s["kind"] for s in seg] == ["line", "arc", "spot", "line", "stop"]
    assert [s["start_s"] for s in seg] == pytest.approx([0.0, 3.0, 5.0, 7.0, 9.0])
    assert [s["duration_s"] for s in seg] == pytest.approx([3.0, 2.0, 2.0, 2.0, 1.0])
    assert [s["asked_progress_m"] for s in seg[:4]] == pytest.approx([0.9, 0.6, 0.6, 0.2])
    assert [s["progress_share"] for s in seg[:4]] == pytest.approx([2 / 3, 0.5, 1.0, 0.5])
    assert seg[4]["progress_share"] is None and seg[4]["asked_progress_m"] == 0.0
    # Straight: displacements along x.
    assert seg[0]["commanded_displacement_m"] == pytest.approx(0.9)
    assert seg[0]["achieved_displacement_m"] == pytest.approx(0.6)
    assert seg[0]["commanded_yaw_rad"] == 0.0
    # Arc: unit twist (|r|, w) / hypot(r, L); asked 0.6 m of progress.
    norm = math.hypot(0.4, L)
    turned = -0.6 / norm
    assert seg[1]["commanded_yaw_rad"] == pytest.approx(turned)
    assert seg[1]["commanded_displacement_m"] == pytest.approx(2 * 0.4 * abs(math.sin(turned / 2)))
    assert seg[1]["achieved_yaw_rad"] == pytest.approx(turned / 2)
    assert seg[1]["achieved_displacement_m"] == pytest.approx(
        2 * 0.4 * abs(math.sin(turned / 4)))
    # Spot turn: 0.6 m of progress is 0.6 / L rad.
    assert seg[2]["commanded_yaw_rad"] == pytest.approx(0.6 / L)
    assert seg[2]["achieved_yaw_rad"] == pytest.approx(0.6 / L)
    assert seg[2]["commanded_displacement_m"] == pytest.approx(0.0, abs=1e-12)
    assert [s["index"] for s in seg] == [0, 1, 2, 3, 4]


def test_segment_backwards_is_negative_progress() -> None:
    xy = np.column_stack([-0.001 * np.arange(1, 101), np.zeros(100)])
    m = compute_metrics(make_log(xy, np.zeros(100)), STRAIGHT)
    assert m["segments"][0]["achieved_progress_m"] == pytest.approx(-0.1)
    assert m["segments"][0]["progress_share"] == pytest.approx(-0.1 / 0.3)


def test_longest_swing_catches_and_aborts() -> None:
    T = 300
    stance = np.ones((T, 6), bool)
    stance[10:50, 2] = False  # 0.4 s
    stance[100:220, 4] = False  # 1.2 s
    log = make_log(np.zeros((T, 2)), np.zeros(T), stance=stance)
    m = compute_metrics(log, STRAIGHT)
    assert m["longest_swing_s"] == pytest.approx(1.2)
    assert m["catches"] is None and m["swing_aborts"] is None  # not logged
    phase = np.zeros((T, 6), np.int8)
    phase[5:260, 1] = 2  # 2.55 s out of support by the controller's phase
    log.phase = phase
    log.catches = np.minimum(np.arange(T) // 50, 4)
    log.aborts = np.r_[np.zeros(150), np.ones(150)].astype(np.int64)
    m = compute_metrics(log, STRAIGHT)
    assert m["longest_swing_s"] == pytest.approx(2.55)
    assert (m["catches"], m["swing_aborts"]) == (4, 1)
    assert m["rightings"] == 0
    # With lift and touch-down events, back-to-back swings (a touch-down and the next lift
    # at the same time) are two swings, not one long one; a swing open at the end counts
    # to the log's end.
    log.events = event_array([(0.10, 1, "lift"), (0.50, 1, "touchdown"), (0.50, 1, "lift"),
                              (1.10, 1, "return"), (2.00, 3, "lift"), (2.30, 3, "touchdown"),
                              (2.50, 0, "lift")])
    assert longest_swing_s(log) == pytest.approx(0.6)
    log.events = event_array([(0.10, 1, "lift"), (0.50, 1, "touchdown"), (2.20, 0, "lift")])
    assert longest_swing_s(log) == pytest.approx(log.time[-1] - 2.20)
    log.events = event_array([(1.0, -1, "righting"), (1.2, 2, "lift"), (4.0, -1, "righting")])
    assert compute_metrics(log, STRAIGHT)["rightings"] == 2


@pytest.mark.parametrize(
    ("metrics", "ok"),
    [({"falls": 0, "stalled": False}, True), ({"falls": 1, "stalled": False}, False),
     ({"falls": 0, "stalled": True}, False), (None, False)],
)
def test_success_is_no_fall_and_no_stall(metrics, ok) -> None:
    assert success(metrics) is ok


def test_success_of_computed_metrics() -> None:
    walking = make_log(walk_stand_walk(0.2, 10.0, 0.0, 0.0), np.zeros(1000))
    assert success(compute_metrics(walking, STRAIGHT))
    standing = make_log(np.zeros((1000, 2)), np.zeros(1000))
    assert not success(compute_metrics(standing, STRAIGHT))
    arc = DrivingCommand(0.5)
    xy, yaw = follow(arc, 1000, 0.003)
    fallen = np.zeros(1000, bool)
    fallen[500:] = True
    assert not success(compute_metrics(make_log(xy, yaw, fallen=fallen),
                                       CommandSchedule.constant(arc)))


def test_progress_ratios_compare_segments_of_two_runs() -> None:
    cmds = (DrivingCommand(), DrivingCommand(0.0), DrivingCommand.stop())
    schedule = CommandSchedule((0.0, 3.0, 5.0), cmds)
    fast = compute_metrics(make_log(*_segment_log(cmds, (0.2, 0.3, 0.0), (300, 200, 100))),
                           schedule)
    slow = compute_metrics(make_log(*_segment_log(cmds, (0.1, 0.06, 0.0), (300, 200, 100))),
                           schedule)
    assert progress_ratios(slow, fast) == pytest.approx([0.5, 0.2, None])
    assert progress_ratios(fast, slow)[:2] == pytest.approx([2.0, 5.0])
    with pytest.raises(ValueError, match="different command segments"):
        progress_ratios(slow, compute_metrics(make_log(np.zeros((10, 2)), np.zeros(10)),
                                              STRAIGHT))


@pytest.mark.parametrize(("crab", "stalled"), [(0.0, True), (math.pi / 2, False)])
def test_drift_the_command_did_not_ask_for_is_no_progress(crab: float, stalled: bool) -> None:
    # Sliding 8 cm to the left and yawing 0.2 rad in 4 s: stalled when told to walk
    # ahead; progress (about 8 cm of it) when told to crab to the left.
    t = DT * np.arange(1, 401)
    xy = np.column_stack([np.zeros(400), 0.02 * t])
    m = compute_metrics(make_log(xy, 0.05 * t),
                        CommandSchedule.constant(DrivingCommand(math.inf, crab)))
    assert m["stalled"] is stalled
    assert m["displacement_m"] == pytest.approx(0.08)
    assert m["segments"][0]["achieved_progress_m"] == pytest.approx(0.08 * math.sin(crab),
                                                                    abs=1e-12)
