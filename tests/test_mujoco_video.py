"""Offscreen video: frames are real pictures of the robot, they change when it moves, and
the files appear only when complete."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("mujoco")
imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")

from freegait.errors import ConfigError  # noqa: E402
from freegait.interface import Action  # noqa: E402
from freegait.robot import builtin_robot  # noqa: E402
from freegait.sim.mujoco_sim import MujocoSimulator  # noqa: E402
from freegait.terrain import make_terrain  # noqa: E402
from freegait.video import VideoRecorder  # noqa: E402

SMALL = (-1.0, 1.0, -1.0, 1.0)
W, H = 160, 120


@pytest.fixture(scope="module")
def sim():
    robot = builtin_robot("hexapod")
    s = MujocoSimulator(robot, make_terrain("forbidden_cells", density=0.3, seed=2),
                        region=SMALL)
    s.reset(robot.references_in_body)
    return s


def _sway_action(robot, t):
    off = np.array([0.04 * math.sin(2 * math.pi * t), 0.03 * math.sin(2 * math.pi * t), 0.0])
    feet = robot.references_in_body - off
    q, ok = robot.ik(feet)
    return Action(feet, q, ok, np.ones(robot.n_legs, bool))


def _read_video(path):
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = reader.__next__()
    w, h = meta["size"]
    frames = [np.frombuffer(f, dtype=np.uint8).reshape(h, w, 3) for f in reader]
    return meta, np.array(frames)


def test_render_shows_the_robot_and_overlays(sim, tmp_path):
    sim.reset(sim.robot.references_in_body)
    rec = VideoRecorder(sim, tmp_path, width=W, height=H)
    try:
        plain = rec.render().astype(int)
        over = rec.render(direction=0.0, support=np.ones(sim.robot.n_legs, bool)).astype(int)
    finally:
        rec.abort()
    assert plain.shape == (H, W, 3)
    assert plain.std() > 10  # not blank
    # The overlays change pixels: red arrow and green support polygon.
    changed = np.any(plain != over, axis=2)
    assert changed.mean() > 0.005
    r, g, b = over[..., 0], over[..., 1], over[..., 2]
    red = changed & (r - np.maximum(g, b) > 60)
    green = changed & (g - np.maximum(r, b) > 40)
    assert red.sum() > 5
    assert green.sum() > 5


def test_video_of_body_sway(sim, tmp_path):
    robot = sim.robot
    sim.reset(robot.references_in_body)
    with VideoRecorder(sim, tmp_path, width=W, height=H, fps=20.0) as rec:
        for k in range(round(1.0 / sim.dt)):
            sim.apply(_sway_action(robot, k * sim.dt))
            sim.step()
            rec.capture(direction=0.5, support=sim.observe().contact)
    assert rec.frames == 20
    video, poster = tmp_path / "video.mp4", tmp_path / "poster.png"
    assert video.is_file() and poster.is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["poster.png", "video.mp4"]
    meta, frames = _read_video(video)
    assert tuple(meta["size"]) == (W, H)
    assert meta["fps"] == pytest.approx(20.0)
    assert len(frames) == 20
    assert all(f.std() > 10 for f in frames)  # none blank
    # The body sways a quarter period to +4 cm by frame 5 and back through 0 at frame 10.
    diff = np.abs(frames[5].astype(int) - frames[0].astype(int)).mean()
    assert diff > 1.0
    from matplotlib import image as mpimg

    img = mpimg.imread(poster)
    assert img.shape[:2] == (H, W)
    assert img.std() > 0.04


def test_two_poses_give_different_frames(sim, tmp_path):
    robot = sim.robot
    sim.reset(robot.references_in_body)
    rec = VideoRecorder(sim, tmp_path, width=W, height=H)
    first = rec.render()
    feet = robot.references_in_body - np.array([0.0, 0.0, 0.04])  # body 4 cm higher
    for k in range(60):
        s = min(1.0, (k + 1) / 40)
        f = robot.references_in_body * (1 - s) + feet * s
        q, ok = robot.ik(f)
        sim.apply(Action(f, q, ok, np.ones(robot.n_legs, bool)))
        sim.step()
    second = rec.render()
    rec.abort()
    assert np.abs(first.astype(int) - second.astype(int)).mean() > 1.0
    assert list(tmp_path.iterdir()) == []  # nothing published by abort


def test_exception_leaves_no_video(sim, tmp_path):
    sim.reset(sim.robot.references_in_body)
    with pytest.raises(RuntimeError), VideoRecorder(sim, tmp_path, width=W, height=H) as rec:
        for _ in range(5):
            sim.step()
            rec.capture(force=True)
        raise RuntimeError("episode failed")
    assert list(tmp_path.iterdir()) == []


def test_bad_size_is_config_error(sim, tmp_path):
    with pytest.raises(ConfigError) as e:
        VideoRecorder(sim, tmp_path, width=161, height=H)
    assert e.value.field == "video.width"
    with pytest.raises(ConfigError):
        VideoRecorder(sim, tmp_path, fps=0.0)
