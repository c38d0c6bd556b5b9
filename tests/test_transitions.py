"""Transition metrics and the tripod share on synthetic logs with closed-form answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from freegait.command import CommandSchedule, DrivingCommand
from freegait.metrics import compute_metrics
from freegait.transitions import (
    ACCEL_WINDOW_S,
    alternating_share,
    body_acceleration,
)
from test_metrics import DT, make_log


def test_acceleration_of_a_parabola_and_a_circle_is_exact() -> None:
    t = DT * np.arange(400)
    parabola = np.column_stack([0.5 * 0.8 * t**2, 0.1 * t])
    a = body_acceleration(parabola, DT)
    k = round(ACCEL_WINDOW_S / DT)
    assert np.all(np.isnan(a[:k])) and np.all(np.isnan(a[-k:]))
    assert np.allclose(a[k:-k], 0.8, atol=1e-9)
    # Uniform circular motion, radius r, rate w: |a| = r w^2 up to the second difference's
    # known factor (2 - 2 cos(w h)) / h^2 / w^2.
    r, w = 0.5, 0.6
    circle = r * np.column_stack([np.cos(w * t), np.sin(w * t)])
    h = k * DT
    want = r * (2 - 2 * math.cos(w * h)) / h**2
    assert np.allclose(body_acceleration(circle, DT)[k:-k], want, rtol=1e-9)
    assert want == pytest.approx(r * w * w, rel=1e-3)


def test_alternating_share_counts_exact_halves_only() -> None:
    tripod_a = [True, False, True, False, True, False]
    tripod_b = [not x for x in tripod_a]
    one_leg = [True] + [False] * 5
    still = [False] * 6
    rows = np.array([tripod_a, tripod_b, one_leg, still, still, tripod_a])
    # Four rows with a leg in the air, three of them a whole half.
    assert alternating_share(rows) == pytest.approx(0.75)
    assert alternating_share(np.zeros((5, 6), bool)) is None
    assert alternating_share(np.ones((5, 5), bool)) is None


def test_a_sudden_stop_shows_in_the_transition_window_only() -> None:
    # 0.2 m/s, then a change at 3 s after which the body brakes uniformly at 0.5 m/s^2.
    n = 600
    t = DT * np.arange(1, n + 1)
    tc = 3.0
    x = np.where(t < tc, 0.2 * t, 0.2 * tc + 0.2 * (t - tc) - 0.25 * (t - tc) ** 2)
    x = np.where(t > tc + 0.4, 0.2 * tc + 0.2 * 0.4 - 0.25 * 0.16, x)
    idx = (t >= tc + 1e-9).astype(np.int64)
    schedule = CommandSchedule((0.0, tc), (DrivingCommand(), DrivingCommand(crab=0.0)))
    m = compute_metrics(make_log(np.column_stack([x, np.zeros(n)]), np.zeros(n), idx), schedule)
    # The braking gives 0.5 m/s^2 and the corners where it starts and ends spread over the
    # second difference's window; steady walking before is unaccelerated.
    assert 0.25 <= m["transition_accel_peak_mps2"] <= 0.5 + 1e-9
    assert m["steady_accel_p95_mps2"] < m["transition_accel_peak_mps2"]
    # The body stays on the straight line of the new command.
    assert m["transition_tracking_error_m"] == pytest.approx(0.0, abs=1e-12)


def test_no_change_gives_no_transition_figures() -> None:
    t = DT * np.arange(1, 301)
    xy = np.column_stack([0.2 * t, np.zeros_like(t)])
    m = compute_metrics(make_log(xy, np.zeros(300)), CommandSchedule.constant(DrivingCommand()))
    assert m["transition_accel_peak_mps2"] is None
    assert m["transition_tracking_error_m"] is None
    assert m["steady_accel_p95_mps2"] == pytest.approx(0.0, abs=1e-9)
    # No leg ever leaves the ground in this log.
    assert m["tripod_share"] is None
