"""Plots: the pixels show what the log says (bars where legs support, holes where they are)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib import image as mpimg

from freegait.command import CommandSchedule, DrivingCommand
from freegait.log import EpisodeLog
from freegait.plots import gait_diagram, margin_plot, trajectory_plot
from freegait.terrain import make_terrain

DT = 0.01
NAMES = ["L1", "L2", "L3", "R3", "R2", "R1"]


def tripod_log(T: int = 400, falls: tuple[tuple[int, int], ...] = ()) -> EpisodeLog:
    """A tripod gait, period 1 s: legs 0, 2, 4 support in the first half of each period."""
    t = DT * np.arange(1, T + 1)
    first_half = ((np.arange(T) % 100) < 50)
    stance = np.column_stack([first_half if i % 2 == 0 else ~first_half for i in range(6)])
    x = 0.1 * t
    body = np.column_stack([x, 0.02 * np.sin(t), np.full(T, 0.1)])
    refs = np.array([[0.2, 0.2], [0.0, 0.25], [-0.2, 0.2], [-0.2, -0.2], [0.0, -0.25],
                     [0.2, -0.2]])
    feet = np.zeros((T, 6, 3))
    feet[:, :, :2] = refs[None] + body[:, None, :2]
    fallen = np.zeros(T, bool)
    for a, b in falls:
        fallen[a:b] = True
    margin = np.where(fallen, -0.01, 0.04 + 0.01 * np.sin(3 * t))
    return EpisodeLog(
        time=t, body_xyz=body, body_rpy=np.zeros((T, 3)), com_xyz=body.copy(),
        feet_in_world=feet,
        contact=stance.copy(), stance=stance, margin=margin, fallen=fallen,
        violation=np.zeros(T, bool), command_index=np.zeros(T, np.int64),
        steps=np.zeros(T, np.int64), retries=np.zeros(T, np.int64),
        escapes=np.zeros(T, np.int64), escaping=np.zeros(T, bool),
        meta={"leg_names": NAMES, "control_dt": DT, "characteristic_length": 0.27,
              "speed": 0.3, "stability_margin": 0.02,
              "initial_body_xyz": [0.0, 0.0, 0.1], "initial_body_rpy": [0.0, 0.0, 0.0]},
    )


def grey(path: Path) -> np.ndarray:
    img = mpimg.imread(path)
    return img[..., :3].mean(axis=-1)


def test_gait_diagram_shows_the_tripod(tmp_path: Path) -> None:
    path = tmp_path / "gait.png"
    frame = gait_diagram(tripod_log(), path)
    img = grey(path)
    assert img.shape == (frame.height, frame.width)
    assert img.std() > 0.2  # about half the plot area is dark
    # Tick k covers the interval (t_k - dt, t_k]; legs 0, 2, 4 support in [0, 0.5) s of
    # each period, so at t = p + 0.25 s they are dark and the others white, and reversed
    # at t = p + 0.75 s.
    for period in range(4):
        for leg in range(6):
            for offset, supports in ((0.25, leg % 2 == 0), (0.75, leg % 2 == 1)):
                col, row = frame.to_pixel(period + offset, leg)
                value = img[row, col]
                if supports:
                    assert value < 0.25, (period, leg, offset, value)
                else:
                    assert value > 0.9, (period, leg, offset, value)


def test_gait_diagram_rows_follow_the_legs(tmp_path: Path) -> None:
    log = tripod_log()
    log.stance[:, 3] = False  # R3 never supports: its whole row is white
    log.stance[:, 5] = True  # R1 always supports: its whole row is dark
    frame = gait_diagram(log, tmp_path / "g.png")
    img = grey(tmp_path / "g.png")
    cols = [frame.to_pixel(t, 0)[0] for t in np.linspace(0.1, 3.9, 30)]
    row3 = frame.to_pixel(0, 3)[1]
    row5 = frame.to_pixel(0, 5)[1]
    assert np.all(img[row3, cols] > 0.9)
    assert np.all(img[row5, cols] < 0.25)


def test_trajectory_plot_over_terrain_shows_holes_and_path(tmp_path: Path) -> None:
    log = tripod_log()
    terrain = make_terrain("forbidden_cells", cell=0.05, density=0.4, seed=2,
                           start_clear_radius=0.0)
    path = tmp_path / "traj.png"
    frame = trajectory_plot(log, CommandSchedule.constant(DrivingCommand()), path, terrain)
    img = mpimg.imread(path)[..., :3]
    assert img.std() > 0.1
    # Pixels far from anything drawn on top: black exactly where the terrain has holes.
    rng = np.random.default_rng(0)
    checked = {"hole": 0, "solid": 0}
    xs = rng.uniform(*frame.xlim, 400)
    ys = rng.uniform(*frame.ylim, 400)
    drawn = np.vstack([log.body_xyz[:, :2], log.feet_in_world[:, :, :2].reshape(-1, 2)])
    for x, y in zip(xs, ys, strict=True):
        if np.min(np.hypot(*(drawn - (x, y)).T)) < 0.04:
            continue
        cx, cy = 0.05 * (np.floor(x / 0.05) + 0.5), 0.05 * (np.floor(y / 0.05) + 0.5)
        if np.hypot(x - cx, y - cy) > 0.012:  # away from cell edges (pixel rounding)
            continue
        col, row = frame.to_pixel(x, y)
        if col < frame.left + 140 and row < frame.top + 110:  # under the legend
            continue
        black = bool(np.all(img[row, col] < 0.05))
        hole = not bool(terrain.solid(x, y))
        assert black == hole, (x, y, img[row, col])
        checked["hole" if hole else "solid"] += 1
    assert checked["hole"] > 10 and checked["solid"] > 10
    # The start marker (green) sits at the first body position.
    col, row = frame.to_pixel(*log.body_xyz[0, :2])
    r, g, b = img[row, col]
    assert g > 0.45 and g > r + 0.2 and g > b + 0.2


def test_trajectory_plot_has_equal_aspect_and_the_commanded_arc(tmp_path: Path) -> None:
    log = tripod_log()
    theta = np.linspace(0.0, 1.2, log.n_ticks)
    log.body_xyz[:, 0] = 0.5 * np.sin(theta)
    log.body_xyz[:, 1] = 0.5 - 0.5 * np.cos(theta)
    log.body_rpy[:, 2] = theta
    frame = trajectory_plot(log, CommandSchedule.constant(DrivingCommand(0.5)),
                            tmp_path / "arc.png")
    sx = (frame.right - frame.left) / (frame.xlim[1] - frame.xlim[0])
    sy = (frame.bottom - frame.top) / (frame.ylim[1] - frame.ylim[0])
    assert sx == pytest.approx(sy, rel=0.01)
    img = mpimg.imread(tmp_path / "arc.png")[..., :3]
    # The body path (red) covers the arc; sample points along it.
    hits = 0
    for th in np.linspace(0.2, 1.0, 20):
        col, row = frame.to_pixel(0.5 * np.sin(th), 0.5 - 0.5 * np.cos(th))
        patch = img[row - 2 : row + 3, col - 2 : col + 3].reshape(-1, 3)
        red = (patch[:, 0] > 0.6) & (patch[:, 1] < 0.4) & (patch[:, 2] < 0.4)
        blue = (patch[:, 2] > 0.5) & (patch[:, 0] < 0.4)
        hits += bool(red.any() or blue.any())
    assert hits == 20
    # Far from the arc the background is white.
    col, row = frame.to_pixel(0.45, 0.05)
    assert np.all(img[row, col] > 0.95)


def test_margin_plot_shades_falls(tmp_path: Path) -> None:
    log = tripod_log(falls=((100, 150), (300, 320)))
    frame = margin_plot(log, tmp_path / "m.png")
    img = mpimg.imread(tmp_path / "m.png")[..., :3]
    assert img.std() > 0.05
    y = frame.ylim[1] - 0.03 * (frame.ylim[1] - frame.ylim[0])  # above the curve: background
    for t, shaded in ((1.25, True), (3.1, True), (0.5, False), (2.0, False), (3.6, False)):
        col, row = frame.to_pixel(t, y)
        r, g, b = img[row, col]
        if shaded:
            assert r > g + 0.1 and r > b + 0.1, (t, img[row, col])
        else:
            assert np.all(img[row, col] > 0.95), (t, img[row, col])
    # The zero line (fall threshold) is drawn in black at y = 0.
    col, row = frame.to_pixel(2.0, 0.0)
    assert img[row - 1 : row + 2, col].min() < 0.2


def test_gait_diagram_shades_swing_phases_and_marks_events(tmp_path: Path) -> None:
    from freegait.log import EVENT_DTYPE
    from freegait.plots import LIFT_COLOUR, LOWER_COLOUR

    log = tripod_log()
    # Each swing half-period of 0.5 s: 0.1 s lift, 0.3 s transfer, 0.1 s lower.
    k = np.arange(log.n_ticks) % 50
    swing_phase = np.where(k < 10, 1, np.where(k < 40, 2, 3))
    log.phase = np.where(log.stance, 0, swing_phase[:, None]).astype(np.int8)
    log.events = np.array([(1.6, 1, "refusal"), (2.6, 3, "catch"), (3.2, 5, "abort"),
                           (0.3, -1, "escape")], dtype=EVENT_DTYPE)
    path = tmp_path / "gait.png"
    frame = gait_diagram(log, path)
    img = mpimg.imread(path)[..., :3]

    def colour(hex_colour: str) -> np.ndarray:
        return np.array([int(hex_colour[i : i + 2], 16) / 255 for i in (1, 3, 5)])

    # Leg 1 swings in [0, 0.5) s of each period: lift, transfer, lower at 0.05, 0.25, 0.45 s.
    for t, want in ((1.05, colour(LIFT_COLOUR)), (2.25, np.ones(3)),
                    (2.45, colour(LOWER_COLOUR)), (2.75, np.full(3, 0x20 / 255))):
        col, row = frame.to_pixel(t, 1)
        got = img[row + 6, col]  # below the row centre, clear of event marks
        assert np.abs(got - want).max() < 0.05, (t, got, want)
    # A refusal is a red tick on its leg's row at its time.
    col, row = frame.to_pixel(1.6, 1)
    patch = img[row - 3 : row + 4, col - 1 : col + 2].reshape(-1, 3)
    assert np.any((patch[:, 0] > 0.7) & (patch[:, 1] < 0.3) & (patch[:, 2] < 0.3))
    # Not on the other rows at that time.
    for leg in (0, 2):
        col, row = frame.to_pixel(1.6, leg)
        patch = img[row - 3 : row + 4, col - 1 : col + 2].reshape(-1, 3)
        assert not np.any((patch[:, 0] > 0.7) & (patch[:, 1] < 0.3) & (patch[:, 2] < 0.3))
    # The catch (orange) and the abort (purple) sit on their rows.
    col, row = frame.to_pixel(2.6, 3)
    patch = img[row - 3 : row + 4, col - 3 : col + 4].reshape(-1, 3)
    assert np.any((patch[:, 0] > 0.9) & (patch[:, 1] > 0.4) & (patch[:, 1] < 0.6)
                  & (patch[:, 2] < 0.2))
    col, row = frame.to_pixel(3.2, 5)
    patch = img[row - 3 : row + 4, col - 3 : col + 4].reshape(-1, 3)
    assert np.any((patch[:, 0] > 0.5) & (patch[:, 1] < 0.5) & (patch[:, 2] > 0.6))
    # The escape is a line across all rows.
    for leg in range(6):
        col, row = frame.to_pixel(0.3, leg)
        patch = img[row - 8 : row + 9, col - 1 : col + 2].reshape(-1, 3)
        assert np.any(patch[:, 2] - patch[:, 0] > 0.4), leg
