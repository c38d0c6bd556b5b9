"""The rendering benchmark: frames per second of the MuJoCo video at the demo's size.

Frames of the representative MuJoCo episode (see :mod:`freegait.bench`) are captured while it
runs; then :meth:`freegait.video.VideoRecorder.close` renders them at 640 x 360 with the
overlays (commanded direction, support polygon) and encodes them with ffmpeg, and that is
what is timed: the rate a user waits for after the simulation.
"""

from __future__ import annotations

import importlib.util
import tempfile
import time
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from freegait.bench import BenchConfig


def bench_render(cfg: BenchConfig) -> dict[str, Any]:
    """Frames per second rendering and encoding 640 x 360 video with overlays."""
    if importlib.util.find_spec("mujoco") is None:
        return {"skipped": "mujoco is not installed"}
    from freegait.bench import representative_scenario_text
    from freegait.episode import EpisodeStepper
    from freegait.scenario import load_scenario
    from freegait.video import VideoRecorder

    duration = 1.0 if cfg.quick else 6.0
    scenario = load_scenario(representative_scenario_text("mujoco", duration, cfg.seed))
    # The same robot, simulator and controller set-up as every episode (EpisodeStepper).
    stepper = EpisodeStepper(scenario)
    with tempfile.TemporaryDirectory() as tmp:
        camera = VideoRecorder(stepper.sim, tmp, progress=False)
        for _ in range(scenario.n_ticks):
            tick = stepper.step()
            camera.capture(tick.command.crab, tick.action.stance)
        frames = camera.frames
        cpu0, wall0 = time.process_time(), time.perf_counter()
        camera.close()
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    return {"frames": frames, "width": camera.width, "height": camera.height,
            "wall_time_s": wall, "frames_per_s": frames / wall,
            "cpu_time_s_this_process": cpu}


__all__ = ["bench_render"]
