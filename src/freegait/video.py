"""Offscreen video of a MuJoCo episode: a camera tracking the robot, with overlays.

:class:`VideoRecorder` renders frames with :class:`mujoco.Renderer` from a camera that tracks
the robot's body, draws the commanded direction of motion as an arrow and the support
polygon as thin capsules between the supporting feet, streams the frames to ffmpeg
(H.264, yuv420p, ``+faststart``, so browsers play the file) and saves one frame as a PNG
poster. During the episode :meth:`VideoRecorder.capture` only stores the joint state of
each frame; :meth:`VideoRecorder.close` renders and encodes them (with its own progress
bar), so the simulation's wall time is not inflated by rendering. The terrain is drawn from
two non-colliding copies (a fine patch that follows the robot and a coarse far field; see
:class:`freegait.sim.mujoco_model.VisualTerrain`): drawing the 1 cm collision heightfield of
a whole region is ~5x slower with a software OpenGL. Files are written under temporary
names and renamed at :meth:`VideoRecorder.close`, so a crash never leaves a
half-written ``video.mp4`` that looks complete.

Without a display, ``MUJOCO_GL`` defaults to ``egl`` (set before MuJoCo is imported).
"""

from __future__ import annotations

import os

if not os.environ.get("DISPLAY"):
    os.environ.setdefault("MUJOCO_GL", "egl")

import contextlib
import math
from collections.abc import Generator
from pathlib import Path
from types import TracebackType
from typing import Any

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from freegait.errors import ConfigError, SimulationError
from freegait.outputs import temp_beside
from freegait.sim.mujoco_model import VISUAL_FAR, VISUAL_NEAR, place_visual_patch, visual_terrain
from freegait.sim.mujoco_sim import MujocoSimulator
from freegait.stability import convex_hull

#: Frames from which :meth:`VideoRecorder.close` shows a progress bar (progress=None).
PROGRESS_FRAMES = 50

#: Facets of drawn capsules and spheres (MuJoCo's ``numslices``, ``numstacks``; defaults 28
#: and 16): at 640 x 360 the legs look as round with fewer, and a frame costs less.
CURVE_SLICES, CURVE_STACKS = 12, 8

_ARROW_RGBA = np.array([0.95, 0.15, 0.10, 1.0], dtype=np.float32)
_SUPPORT_RGBA = np.array([0.10, 0.80, 0.20, 1.0], dtype=np.float32)


def _check_size(field: str, value: object) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 16 or value % 2:
        raise ConfigError(field, f"must be an even integer >= 16 pixels, got {value!r}")
    return value


class VideoRecorder:
    """Record a :class:`~freegait.sim.mujoco_sim.MujocoSimulator` to ``out_dir``.

    Call :meth:`capture` once per control step (it renders only when a frame is due, at
    ``fps`` in simulated time, so the video plays in real time), then :meth:`close`. Use as a
    context manager to discard the partial files if the episode raises.

    Args:
        sim: the simulator to film (after ``reset``).
        out_dir: directory for ``video_name`` and ``poster_name`` (created if missing).
        width, height: frame size [pixels], even (yuv420p). Default 640 x 360.
        fps: frames per simulated second. Default 25.
        distance: camera distance [m] (default: 3.5 x the robot's characteristic length
            plus half its body length).
        azimuth, elevation: camera angles [deg] (default 135, -25: from front-left, above).
        poster_time: simulated time [s] of the poster frame (``None``: the last frame).
        video_name, poster_name: file names inside ``out_dir``.
        quality: ffmpeg quality 0-10 (imageio-ffmpeg's scale). Default 7.
        shadows: render shadows. Off by default: with Mesa's software renderer they cost
            about 2.5x.
        antialias: multisamples per pixel of the offscreen buffer (MuJoCo's
            ``offsamples``). 0 by default: with a software renderer 4x multisampling more
            than doubles the cost of a frame (docs/performance.md).
        preset: x264 speed preset; ``veryfast`` encodes several times faster than x264's
            default at a slightly larger file for the same quality.
        progress: progress bar on stderr while rendering at :meth:`close`: True always,
            False never, None when there are at least ``PROGRESS_FRAMES`` frames.
    """

    def __init__(
        self,
        sim: MujocoSimulator,
        out_dir: str | os.PathLike[str],
        *,
        width: int = 640,
        height: int = 360,
        fps: float = 25.0,
        distance: float | None = None,
        azimuth: float = 135.0,
        elevation: float = -25.0,
        poster_time: float | None = None,
        video_name: str = "video.mp4",
        poster_name: str = "poster.png",
        quality: float = 7.0,
        shadows: bool = False,
        antialias: int = 0,
        preset: str = "veryfast",
        progress: bool | None = None,
    ) -> None:
        self.width = _check_size("video.width", width)
        self.height = _check_size("video.height", height)
        if not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
            raise ConfigError("video.fps", f"must be a number > 0, got {fps!r}")
        if not isinstance(antialias, int) or isinstance(antialias, bool) or antialias < 0:
            raise ConfigError("video.antialias", f"must be an integer >= 0, got {antialias!r}")
        self.fps = float(fps)
        self.sim = sim
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.video_path = self.out_dir / video_name
        self.poster_path = self.out_dir / poster_name
        self.poster_time = poster_time
        self.quality = float(quality)
        self.preset = str(preset)
        self._renderer = self._make_renderer(antialias, shadows)
        # One frame buffer for the whole video: rendering writes into it, ffmpeg reads it.
        self._frame = np.empty((self.height, self.width, 3), dtype=np.uint8)
        self.camera = self._make_camera(distance, azimuth, elevation)
        self._option = mujoco.MjvOption()
        self._next_time: float | None = None
        self._frames = 0
        self._pending: list[tuple[float, NDArray[np.float64], Any, Any]] = []
        self._poster_index: int | None = None
        self.progress = progress
        self._poster: NDArray[np.uint8] | None = None
        self._writer: Generator[Any, Any, Any] | None = None
        self._tmp_video: Path | None = None
        self._closed = False

    def _make_renderer(self, antialias: int, shadows: bool) -> mujoco.Renderer:
        """The offscreen renderer, with the model's drawing settings and the drawn terrain's
        fine patch placed under the robot before the context uploads it."""
        model = self.sim.model
        vis = model.vis.global_
        vis.offwidth = max(int(vis.offwidth), self.width)
        vis.offheight = max(int(vis.offheight), self.height)
        model.vis.quality.offsamples = antialias
        model.vis.quality.numslices = min(int(model.vis.quality.numslices), CURVE_SLICES)
        model.vis.quality.numstacks = min(int(model.vis.quality.numstacks), CURVE_STACKS)
        # The drawn terrain: a fine patch that follows the robot over a coarse far field
        # (freegait.sim.mujoco_model.VisualTerrain).
        self._view, self._far = visual_terrain(model, self.sim.terrain)
        torso = model.body("torso").id
        self._patch_centre = np.array(self.sim.data.xpos[torso][:2], dtype=float)
        place_visual_patch(model, self.sim.terrain, self._view, self._far, *self._patch_centre)
        renderer = mujoco.Renderer(model, height=self.height, width=self.width)
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = bool(shadows)
        return renderer

    def _make_camera(self, distance: float | None, azimuth: float,
                     elevation: float) -> mujoco.MjvCamera:
        """A camera tracking the robot's body (see the class's arguments)."""
        camera = mujoco.MjvCamera()
        camera.type = mujoco.mjtCamera.mjCAMERA_TRACKING
        camera.trackbodyid = self.sim.model.body("torso").id
        robot = self.sim.robot
        camera.distance = (
            float(distance) if distance is not None
            else 3.5 * robot.characteristic_length + 0.5 * robot.body_length
        )
        camera.azimuth = float(azimuth)
        camera.elevation = float(elevation)
        camera.lookat[:] = self.sim.data.xpos[camera.trackbodyid]
        return camera

    # ---- rendering ------------------------------------------------------------------------
    def render(self, direction: ArrayLike | float | None = None,
               support: ArrayLike | None = None) -> NDArray[np.uint8]:
        """Render the current state now: a new (height, width, 3) uint8 RGB frame.

        Args:
            direction: commanded direction of motion in the body frame: a crab angle [rad]
                (float) or a 2/3-vector (its length is ignored; zero draws no arrow).
            support: the supporting legs, an (n,) bool mask (drawn as the convex hull of
                those feet), or (k, 3) world points of the support polygon.
        """
        return self._render(self.sim.data, direction, support).copy()

    def _render(self, data: Any, direction: ArrayLike | float | None,
                support: ArrayLike | None) -> NDArray[np.uint8]:
        r = self._renderer
        self._follow_patch(data)
        r.update_scene(data, camera=self.camera, scene_option=self._option)
        if direction is not None:
            self._draw_arrow(data, direction)
        if support is not None:
            self._draw_support(data, support)
        return r.render(out=self._frame)

    def _follow_patch(self, data: Any) -> None:
        """Move the fine terrain patch under the robot once it has walked a quarter of it."""
        model = self.sim.model
        xy = data.xpos[self.camera.trackbodyid][:2]
        if np.max(np.abs(xy - self._patch_centre)) < 0.25 * self._view.near_size:
            return
        self._patch_centre = np.array(xy, dtype=float)
        place_visual_patch(model, self.sim.terrain, self._view, self._far, *xy)
        gid = model.geom(VISUAL_NEAR).id
        data.geom_xpos[gid] = model.geom_pos[gid]  # static geom: as mj_kinematics would
        ctx = self._renderer._mjr_context
        for name in (VISUAL_NEAR, VISUAL_FAR):
            mujoco.mjr_uploadHField(model, ctx, model.hfield(name).id)

    def _add_connector(self, kind: int, width: float, a: NDArray[np.float64],
                       b: NDArray[np.float64], rgba: NDArray[np.float32]) -> None:
        scn = self._renderer.scene
        if scn.ngeom >= scn.maxgeom or np.linalg.norm(b - a) < 1e-9:
            return
        g = scn.geoms[scn.ngeom]
        mujoco.mjv_initGeom(g, kind, np.zeros(3), np.zeros(3), np.eye(3).ravel(), rgba)
        mujoco.mjv_connector(g, kind, width, a, b)
        g.category = mujoco.mjtCatBit.mjCAT_DECOR
        scn.ngeom += 1

    def _draw_arrow(self, data: Any, direction: ArrayLike | float) -> None:
        sim = self.sim
        torso = self.camera.trackbodyid
        pose = np.eye(4)
        pose[:3, :3] = data.xmat[torso].reshape(3, 3)
        pose[:3, 3] = data.xpos[torso]
        if np.ndim(direction) == 0:
            angle = float(direction)  # type: ignore[arg-type]
            v = np.array([math.cos(angle), math.sin(angle), 0.0])
        else:
            d = np.asarray(direction, dtype=float).ravel()
            v = np.array([d[0], d[1], d[2] if d.size > 2 else 0.0])
        w = pose[:3, :3] @ v
        w[2] = 0.0
        norm = float(np.linalg.norm(w))
        if norm < 1e-9:
            return
        start = pose[:3, 3] + np.array([0.0, 0.0, sim.robot.body_height / 2 + 0.03])
        end = start + w / norm * 0.8 * sim.robot.body_length
        self._add_connector(mujoco.mjtGeom.mjGEOM_ARROW, 0.012, start, end, _ARROW_RGBA)

    def _draw_support(self, data: Any, support: ArrayLike) -> None:
        s = np.asarray(support)
        feet = data.site_xpos[self.sim._foot_sites]
        if s.dtype == bool:
            if s.shape != (self.sim.robot.n_legs,):
                raise SimulationError(f"support mask must have shape ({self.sim.robot.n_legs},)")
            pts = feet[s]
        else:
            pts = np.asarray(s, dtype=float).reshape(-1, 3)
        if len(pts) < 2:
            return
        hull = convex_hull(pts[:, :2])
        # Lift each hull vertex to the height of the nearest foot (just above the ground).
        idx = [int(np.argmin(np.sum((pts[:, :2] - v) ** 2, axis=1))) for v in hull]
        loop = pts[idx] - np.array([0.0, 0.0, 0.5 * self.sim.params.foot_radius])
        pairs = [(0, 1)] if len(loop) == 2 else [(i, (i + 1) % len(loop))
                                                 for i in range(len(loop))]
        for i, j in pairs:
            self._add_connector(mujoco.mjtGeom.mjGEOM_CAPSULE, 0.003, loop[i], loop[j],
                                _SUPPORT_RGBA)

    # ---- recording ------------------------------------------------------------------------
    def capture(self, direction: ArrayLike | float | None = None,
                support: ArrayLike | None = None, *, force: bool = False) -> bool:
        """Take a frame if one is due (or ``force``); True if it took one.

        Only the state (joint positions) and the overlays are stored here; the frames are
        rendered and encoded at :meth:`close`, so the simulation loop is not slowed by
        rendering and the two get separate progress bars.
        """
        if self._closed:
            raise SimulationError("VideoRecorder is closed")
        t = float(self.sim.data.time)
        if not force and self._next_time is not None and t < self._next_time - 1e-9:
            return False
        if direction is not None and np.ndim(direction) == 0:
            direction = float(direction)  # type: ignore[arg-type]
        elif direction is not None:
            direction = np.array(direction, dtype=float)
        kept = None if support is None else np.array(support)
        self._pending.append((t, self.sim.data.qpos.copy(), direction, kept))
        if self._next_time is None:
            self._next_time = t
        while self._next_time <= t + 1e-9:
            self._next_time += 1.0 / self.fps
        if self.poster_time is None or (self._poster_index is None
                                        and t >= self.poster_time - 1e-9):
            self._poster_index = len(self._pending) - 1
        return True

    def _render_pending(self) -> None:
        """Render and encode the stored frames (a progress bar when it takes a while)."""
        model = self.sim.model
        data = mujoco.MjData(model)
        bar = None
        if self.progress or (self.progress is None and len(self._pending) >= PROGRESS_FRAMES):
            from freegait.terminal_progress import progress_bar

            bar = progress_bar(len(self._pending), "rendering", "frame")
        try:
            for k, (t, qpos, direction, support) in enumerate(self._pending):
                data.qpos[:] = qpos
                data.time = t
                mujoco.mj_kinematics(model, data)
                mujoco.mj_comPos(model, data)  # subtree centres: the tracking camera's target
                mujoco.mj_camlight(model, data)  # light positions and directions
                frame = self._render(data, direction, support)
                self._write(frame)
                if k == self._poster_index:
                    self._poster = frame.copy()
                if bar is not None:
                    bar.update(1)
        finally:
            if bar is not None:
                bar.close()

    def _write(self, frame: NDArray[np.uint8]) -> None:
        if self._writer is None:
            import imageio_ffmpeg

            self._tmp_video = temp_beside(self.video_path)
            self._writer = imageio_ffmpeg.write_frames(
                str(self._tmp_video), (self.width, self.height), fps=self.fps,
                codec="libx264", pix_fmt_in="rgb24", pix_fmt_out="yuv420p",
                quality=self.quality, macro_block_size=2,
                output_params=["-movflags", "+faststart", "-preset", self.preset],
            )
            self._writer.send(None)
        self._writer.send(frame)
        self._frames += 1

    @property
    def frames(self) -> int:
        """Number of frames taken so far (rendered at :meth:`close`)."""
        return len(self._pending)

    def close(self) -> tuple[Path, Path] | None:
        """Finish the video and the poster; returns their paths (None if no frame)."""
        if self._closed:
            return None
        self._closed = True
        try:
            if not self._pending:
                return None
            self._render_pending()
            if self._writer is None or self._poster is None:
                return None
            self._writer.close()
            self._writer = None
            assert self._tmp_video is not None
            os.replace(self._tmp_video, self.video_path)
            self._tmp_video = None
            self._save_poster(self._poster)
            return self.video_path, self.poster_path
        finally:
            self._cleanup()

    def abort(self) -> None:
        """Stop recording and delete the partial video (nothing is published)."""
        self._closed = True
        self._cleanup()

    def _save_poster(self, frame: NDArray[np.uint8]) -> None:
        from matplotlib import image as mpimg

        name = temp_beside(self.poster_path)
        try:
            mpimg.imsave(name, frame, format="png")
            os.replace(name, self.poster_path)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(name)
            raise

    def _cleanup(self) -> None:
        if self._writer is not None:
            with contextlib.suppress(Exception):
                self._writer.close()
            self._writer = None
        if self._tmp_video is not None:
            with contextlib.suppress(OSError):
                self._tmp_video.unlink()
            self._tmp_video = None
        renderer = getattr(self, "_renderer", None)
        if renderer is not None:
            with contextlib.suppress(Exception):
                renderer.close()
            self._renderer = None  # type: ignore[assignment]

    def __enter__(self) -> VideoRecorder:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


__all__ = ["VideoRecorder"]
