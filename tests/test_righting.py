"""Righting: a body tipped far from level stops walking and is levelled about its feet."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from freegait.command import DrivingCommand
from freegait.controller import ControllerConfig, FreeGaitController, Observation, Sensors
from freegait.controller.controller import gravity_in_body
from freegait.controller.righting import Righting, levelling_rotation, tilt_of
from freegait.errors import ConfigError
from freegait.robot import builtin_robot

ROBOT = builtin_robot("hexapod")
DT = 0.01


def _gravity(roll: float, pitch: float) -> np.ndarray:
    """Gravity's direction in the body frame, from Z-Y-X Euler angles (independent of
    the controller's own sensing)."""
    body_to_world = Rotation.from_euler("ZYX", [0.0, pitch, roll]).as_matrix()
    return body_to_world.T @ np.array([0.0, 0.0, -1.0])


def test_tilt_is_the_angle_between_the_body_axis_and_the_vertical() -> None:
    for roll, pitch in [(0.0, 0.0), (0.3, 0.0), (0.0, -0.4), (0.2, 0.35)]:
        expected = math.acos(math.cos(roll) * math.cos(pitch))
        assert tilt_of(_gravity(roll, pitch)) == pytest.approx(expected, abs=1e-12)
        assert tilt_of(gravity_in_body(roll, pitch)) == pytest.approx(expected, abs=1e-12)


def test_levelling_turns_gravity_toward_down_by_at_most_the_step() -> None:
    g = _gravity(0.2, 0.4)
    full = levelling_rotation(g, 10.0)
    np.testing.assert_allclose(full @ g, [0.0, 0.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(full.T @ full, np.eye(3), atol=1e-12)
    step = levelling_rotation(g, 0.05)
    assert math.degrees(Rotation.from_matrix(step).magnitude()) == pytest.approx(
        math.degrees(0.05))
    assert tilt_of(step @ g) == pytest.approx(tilt_of(g) - 0.05, abs=1e-12)
    # No yaw: the body's heading axis stays in the vertical plane it was in.
    np.testing.assert_allclose(levelling_rotation(np.array([0.0, 0.0, -1.0]), 0.1), np.eye(3))


def test_righting_starts_after_the_delay_and_ends_below_the_exit_tilt() -> None:
    r = Righting(0.3, 0.15, 0.5, 3.0)
    assert not any(r.update(DT, 0.35, True) for _ in range(49))
    assert r.update(DT, 0.35, True) and r.count == 1
    assert r.update(DT, 0.2, False)  # hysteresis: still above the exit tilt
    assert not r.update(DT, 0.1, False)
    # A tilt that dips below the entry tilt starts the wait again, and so does a tilt
    # with every supporting foot on the ground (a slope).
    for _ in range(40):
        r.update(DT, 0.35, True)
    r.update(DT, 0.25, True)
    assert not any(r.update(DT, 0.35, True) for _ in range(49))
    r.update(DT, 0.35, False)
    assert not any(r.update(DT, 0.35, True) for _ in range(49))
    assert not any(Righting(0.3, 0.15, 0.5, 3.0).update(DT, 0.5, False) for _ in range(500))
    assert Righting(0.0, 0.0, 0.5, 3.0).update(DT, 1.0, True) is False  # 0: off


def test_a_body_that_cannot_be_levelled_walks_on_and_waits_before_righting_again() -> None:
    r = Righting(0.3, 0.15, 0.5, 3.0)
    ticks = [r.update(DT, 0.4, True) for _ in range(1000)]
    # Starts after 0.5 s, gives up 3 s later (to a tick), rests 3 s, starts again.
    on = ticks.index(True)
    off = ticks.index(False, on)
    assert on == 49 and abs((off - on) - 300) <= 1
    assert not any(ticks[off:off + 299])
    assert r.count == 2 and ticks[-1]


#: The supporting foot that hangs in the air (its sensor off) in :func:`_walk`.
HANGING = 3


def _walk(config: ControllerConfig, roll: float, pitch: float, ticks: int):
    """Tick the controller with the IMU reading a constant tilt and every supporting foot but
    :data:`HANGING`'s sensing contact; return per tick the phases, the feet in the body frame
    and the supporting legs."""
    ctl = FreeGaitController(ROBOT, config)
    feet = ROBOT.references_in_body.copy()
    ctl.reset(Sensors(0.0, feet, np.ones(6, bool), roll, pitch))
    out = []
    for k in range(ticks):
        contact = np.array([p == "support" for p in ctl.stats.phases])
        contact[HANGING] = False
        action = ctl.step(Observation(Sensors((k + 1) * DT, feet, contact, roll, pitch),
                                      DrivingCommand()))
        feet = action.feet_in_body
        out.append((ctl.stats.phases, feet.copy(), action.stance.copy()))
    return out


def test_a_tipped_body_stops_lifting_and_levels_about_its_feet() -> None:
    roll, pitch = 0.1, 0.4
    cfg = ControllerConfig(righting_tilt=0.3, righting_delay=0.2)
    ticks = _walk(cfg, roll, pitch, 60)
    g = _gravity(roll, pitch)
    step_angle = cfg.attitude_rate * DT
    started = round(cfg.righting_delay / DT)
    # Before the delay the robot walks (legs lift); after it, no leg that was supporting
    # lifts, and the supporting feet turn about the body by the levelling step each tick
    # (no progress, no balance shift).
    assert any(any(p != "support" for p in phases) for phases, _, _ in ticks[:started])
    for (_, before, s0), (_, after, s1) in zip(ticks[started + 1:started + 10],
                                                ticks[started + 2:started + 11],
                                                strict=True):
        assert not (s0 & ~s1).any()
        both = s0 & s1
        both[HANGING] = False  # pressed down toward the ground it lost
        # The rigid motion of the supporting feet (Kabsch fit about their centroid): it
        # turns gravity toward the body's -z by the attitude rate's step (a balance yaw
        # would not change the tilt), with nothing left over.
        p, q = before[both] - before[both].mean(0), after[both] - after[both].mean(0)
        fit, rms = Rotation.align_vectors(q, p)
        assert rms < 1e-7  # [m]
        turned = fit.as_matrix() @ g
        assert tilt_of(turned) == pytest.approx(tilt_of(g) - step_angle, abs=1e-9)


def test_without_righting_the_tipped_body_keeps_stepping() -> None:
    ticks = _walk(ControllerConfig(righting_tilt=0.0), 0.1, 0.4, 60)
    assert any(any(p != "support" for p in phases) for phases, _, _ in ticks[30:])


def test_defaults_and_bad_settings_name_the_field() -> None:
    cfg = ControllerConfig()
    assert (cfg.righting_tilt, cfg.righting_delay, cfg.righting_limit) == (0.2, 0.5, 3.0)
    for field, value in [("righting_tilt", -0.1), ("righting_delay", 0.0)]:
        with pytest.raises(ConfigError, match=f"controller.{field}"):
            ControllerConfig(**{field: value})
