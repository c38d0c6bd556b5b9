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
    from freegait.controller import FreeGaitController
    from freegait.interface import Observation
    from freegait.run import make_simulator
    from freegait.scenario import load_scenario
    from freegait.video import VideoRecorder

    duration = 1.0 if cfg.quick else 6.0
    scenario = load_scenario(representative_scenario_text("mujoco", duration, cfg.seed))
    robot = scenario.build_robot()
    sim = make_simulator(scenario, robot, scenario.build_terrain())
    controller = FreeGaitController(robot, scenario.controller.with_feet(sim.foot_radius))
    sim.reset(scenario.initial_feet(robot))
    controller.reset(sim.observe())
    schedule = scenario.schedule
    with tempfile.TemporaryDirectory() as tmp:
        camera = VideoRecorder(sim, tmp, progress=False)
        for _ in range(scenario.n_ticks):
            sensors = sim.observe()
            command = schedule.commands[schedule.index_at(sensors.time)]
            action = controller.step(Observation(sensors, command))
            sim.apply(action)
            sim.step()
            camera.capture(command.crab, action.stance)
        frames = camera.frames
        cpu0, wall0 = time.process_time(), time.perf_counter()
        camera.close()
        wall, cpu = time.perf_counter() - wall0, time.process_time() - cpu0
    return {"frames": frames, "width": camera.width, "height": camera.height,
            "wall_time_s": wall, "frames_per_s": frames / wall,
            "cpu_time_s_this_process": cpu}


__all__ = ["bench_render"]
