"""Supporting feet standing in holes, counted tick by tick on constructed logs."""

from __future__ import annotations

import numpy as np
import pytest

from freegait.command import CommandSchedule, DrivingCommand
from freegait.footing import IN_HOLE_DEPTH_M, feet_in_holes, hole_stance_metrics
from freegait.log import EpisodeLog
from freegait.metrics import compute_metrics
from freegait.terrain import flat, forbidden_cells

DT = 0.01
T = 100


def _terrain():
    return forbidden_cells(seed=3, cell=0.05, density=0.3, base={"kind": "rough", "seed": 5})


def _spots(terrain) -> tuple[np.ndarray, np.ndarray]:
    """A point in the middle of a hole cell and one in the middle of a solid cell, away
    from the cleared start."""
    centres = 0.025 + 0.05 * np.arange(20, 40)
    x, y = (a.ravel() for a in np.meshgrid(centres, centres))
    solid = np.asarray(terrain.solid(x, y))
    hole = np.array([x[~solid][0], y[~solid][0]])
    ground = np.array([x[solid][0], y[solid][0]])
    return hole, ground


def _surface(terrain, xy: np.ndarray) -> float:
    return float(terrain.hole_floor(xy[:1], xy[1:])[0]) + terrain.hole_depth


def _log(feet: np.ndarray, stance: np.ndarray) -> EpisodeLog:
    body = np.tile([0.0, 0.0, 0.1], (T, 1))
    return EpisodeLog(
        time=DT * np.arange(1, T + 1), body_xyz=body, body_rpy=np.zeros((T, 3)),
        com_xyz=body, feet_in_world=feet, contact=stance.copy(), stance=stance,
        margin=np.full(T, 0.05), fallen=np.zeros(T, bool), violation=np.zeros(T, bool),
        command_index=np.zeros(T, np.int64), steps=np.zeros(T, np.int64),
        retries=np.zeros(T, np.int64), escapes=np.zeros(T, np.int64),
        escaping=np.zeros(T, bool),
        meta={"characteristic_length": 0.25, "control_dt": DT, "speed": 0.1},
    )


def _episode(terrain):
    """Leg 0 stands on ground throughout; leg 1 stands on ground, slides 5 cm down into a
    hole at tick 30, swings (ticks 50-59, still in the hole) and stands there again until
    tick 80, then on ground. Leg 1 supports in the hole for ticks 30-49 and 60-79."""
    hole, ground = _spots(terrain)
    feet = np.zeros((T, 2, 3))
    feet[:, :, :2] = ground
    feet[:, :, 2] = _surface(terrain, ground) + 0.01
    feet[30:80, 1, :2] = hole
    feet[30:80, 1, 2] = _surface(terrain, hole) - 0.05
    stance = np.ones((T, 2), bool)
    stance[50:60, 1] = False
    return feet, stance


def test_a_supporting_foot_in_a_hole_is_counted_only_while_it_supports() -> None:
    terrain = _terrain()
    feet, stance = _episode(terrain)
    got = hole_stance_metrics(_log(feet, stance), terrain, DT)
    assert got["hole_stance_s"] == pytest.approx(40 * DT)
    assert got["longest_hole_stance_s"] == pytest.approx(20 * DT)
    inside = feet_in_holes(_log(feet, stance), terrain)
    assert inside[:, 0].sum() == 0 and inside[:, 1].sum() == 50


def test_a_foot_over_a_hole_at_the_surface_or_deep_on_ground_is_not_in_it() -> None:
    terrain = _terrain()
    hole, ground = _spots(terrain)
    feet, stance = _episode(terrain)
    # Over the hole but not below the surface around it: a foot held on the rim.
    feet[30:80, 1, 2] = _surface(terrain, hole) - 0.9 * IN_HOLE_DEPTH_M
    assert hole_stance_metrics(_log(feet, stance), terrain, DT)["hole_stance_s"] == 0.0
    # Low, but over solid ground.
    feet[30:80, 1, :2] = ground
    feet[30:80, 1, 2] = _surface(terrain, ground) - 0.05
    assert hole_stance_metrics(_log(feet, stance), terrain, DT)["hole_stance_s"] == 0.0


def test_episode_metrics_carry_it_when_the_terrain_is_known() -> None:
    terrain = _terrain()
    feet, stance = _episode(terrain)
    schedule = CommandSchedule.constant(DrivingCommand())
    log = _log(feet, stance)
    with_terrain = compute_metrics(log, schedule, terrain)
    assert with_terrain["hole_stance_s"] == pytest.approx(0.4)
    assert with_terrain["longest_hole_stance_s"] == pytest.approx(0.2)
    assert "hole_stance_s" not in compute_metrics(log, schedule)
    level = flat()
    assert compute_metrics(log, schedule, level)["hole_stance_s"] == 0.0


def test_a_log_longer_than_a_block_is_judged_tick_by_tick_the_same(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    terrain = _terrain()
    feet, stance = _episode(terrain)
    whole = feet_in_holes(_log(feet, stance), terrain)
    monkeypatch.setattr("freegait.footing.BLOCK_TICKS", 7)  # blocks that split the hole stretches
    assert np.array_equal(feet_in_holes(_log(feet, stance), terrain), whole)
