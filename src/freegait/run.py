"""Run one episode of a scenario, and write its outputs.

The loop is the sense-act cycle of a real robot: every control tick the simulator is
observed, the command in force is looked up, the controller acts, the simulator steps, and
the ground truth is logged (for metrics and plots only; the controller never sees it).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from freegait.episode import EpisodeStepper, Tick
from freegait.episode_outputs import write_outputs
from freegait.errors import ConfigError
from freegait.geometry import matrix_to_rpy
from freegait.log import EpisodeLog, LogRecorder
from freegait.metrics import compute_metrics
from freegait.paths import can_move
from freegait.robot.inspect import stance_record
from freegait.scenario import Scenario
from freegait.terminal_progress import progress_bar

#: Episodes expected to take longer than this [s] of wall time get a progress bar.
PROGRESS_AFTER_S = 3.0
#: Ticks timed before deciding whether to show the progress bar.
PROGRESS_PROBE_TICKS = 100

@dataclass(frozen=True)
class EpisodeResult:
    """The outcome of one episode.

    Attributes:
        log: the per-tick log.
        metrics: the episode's metrics (see :func:`freegait.metrics.compute_metrics`).
        scenario: the scenario that was run.
        terrain: the terrain it ran on (for plots).
        files: output files written (name -> path), if any.
    """

    log: EpisodeLog
    metrics: dict[str, Any]
    scenario: Scenario | None = None
    terrain: Any = None
    files: dict[str, Path] | None = None


def make_simulator(scenario: Scenario, robot: Any, terrain: Any) -> Any:
    """The scenario's simulator; MuJoCo is imported only when asked for."""
    if scenario.sim == "kinematic":
        from freegait.sim.kinematic import KinematicSimulator

        return KinematicSimulator(robot, terrain, control_dt=scenario.control_dt)
    try:
        from freegait.sim.mujoco_sim import MujocoSimulator
    except ImportError as exc:
        raise ConfigError(
            "sim", f"'mujoco' needs the MuJoCo extra (pip install 'freegait[mujoco]'): {exc}"
        ) from None
    return MujocoSimulator(robot, terrain, scenario.mujoco, control_dt=scenario.control_dt)


class _Progress:
    """A tqdm bar on stderr: always, never, or once the episode proves long."""

    def __init__(self, mode: bool | None, total: int, label: str) -> None:
        self.mode, self.total, self.label = mode, total, label
        self.bar: Any = None
        self.start = time.perf_counter()
        if mode:
            self._open(0)

    def _open(self, done: int) -> None:
        self.bar = progress_bar(self.total, self.label, "tick", initial=done)

    def update(self, done: int) -> None:
        if self.bar is not None:
            self.bar.update(1)
        elif self.mode is None and done == PROGRESS_PROBE_TICKS:
            rate = (time.perf_counter() - self.start) / done
            if rate * self.total > PROGRESS_AFTER_S:
                self._open(done)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def run_episode(
    scenario: Scenario,
    *,
    progress: bool | None = None,
    out_dir: str | Path | None = None,
    video: bool = False,
    on_tick: Callable[[int, Any], None] | None = None,
    interruptible: bool = False,
    setup: Callable[[EpisodeStepper], None] | None = None,
) -> EpisodeResult:
    """Simulate one episode of ``scenario``.

    Args:
        scenario: what to run.
        progress: progress bar on stderr: True always, False never, None when the episode
            is expected to take over ~3 s of wall time (judged on the first 100 ticks).
        out_dir: when given, :func:`write_outputs` writes everything there at the end.
        video: record ``video.mp4`` and ``poster.png`` into ``out_dir`` (MuJoCo only).
        on_tick: optional callback ``(tick, ground_truth)`` after every step.
        interruptible: on Ctrl-C (KeyboardInterrupt) after at least one tick, stop and
            return what was simulated, with ``metrics["interrupted"] = True``.
        setup: optional callback given the episode once, before its first tick (for
            example to lend the controller a foothold classifier).
    """
    _check_video(scenario, out_dir, video)
    episode = EpisodeStepper(scenario)
    if setup is not None:
        setup(episode)
    camera = _open_camera(episode, out_dir, progress) if video else None
    recorder = LogRecorder()
    loop = _simulate(episode, recorder, camera, progress, on_tick, interruptible)
    return _finish(scenario, episode, recorder, loop, out_dir)


def _check_video(scenario: Scenario, out_dir: str | Path | None, video: bool) -> None:
    if video and out_dir is None:
        raise ConfigError("video", "needs an output directory")
    if video and scenario.sim != "mujoco":
        raise ConfigError("video", 'needs sim = "mujoco" (the kinematic simulator has no renderer)')


def _open_camera(episode: EpisodeStepper, out_dir: str | Path | None,
                 progress: bool | None) -> Any:
    from freegait.video import VideoRecorder

    return VideoRecorder(episode.sim, out_dir, progress=progress)  # type: ignore[arg-type]


@dataclass(frozen=True)
class _Loop:
    """What the tick loop leaves behind besides the log."""

    stroke: float
    wall_time: float
    interrupted: bool


def _simulate(
    episode: EpisodeStepper,
    recorder: LogRecorder,
    camera: Any,
    progress: bool | None,
    on_tick: Callable[[int, Any], None] | None,
    interruptible: bool,
) -> _Loop:
    """Step the episode to its end, recording every tick (and filming, with a camera)."""
    scenario = episode.scenario
    n_ticks = scenario.n_ticks
    bar = _Progress(progress, n_ticks, f"{scenario.sim} sim")
    wall_start = time.perf_counter()
    stroke = 0.0
    interrupted = False
    recorded = 0
    try:
        for tick_index in range(n_ticks):
            tick = episode.step()
            stats = episode.controller.stats
            stroke = float(stats.stroke) if stats.stroke else stroke
            _record(recorder, tick, stats, episode)
            recorded += 1
            if camera is not None:
                _film(camera, tick, episode)
            if on_tick is not None:
                on_tick(tick_index, tick.truth)
            bar.update(tick_index + 1)
    except KeyboardInterrupt:
        if camera is not None:
            camera.abort()
            camera = None
        if not interruptible or recorded == 0:
            raise
        interrupted = True
    except BaseException:
        if camera is not None:
            camera.abort()
        raise
    finally:
        bar.close()
    wall_time = time.perf_counter() - wall_start
    if camera is not None:
        camera.close()
    return _Loop(stroke=stroke, wall_time=wall_time, interrupted=interrupted)


def _film(camera: Any, tick: Tick, episode: EpisodeStepper) -> None:
    """One video frame; the crab arrow only while the command moves the body on a path."""
    command = tick.command
    length = episode.robot.characteristic_length
    moving = can_move(command, length, episode.scenario.controller.speed) and command.radius != 0.0
    camera.capture(command.crab if moving else None, tick.action.stance)


def _finish(scenario: Scenario, episode: EpisodeStepper, recorder: LogRecorder, loop: _Loop,
            out_dir: str | Path | None) -> EpisodeResult:
    """The log, the metrics and (with ``out_dir``) the written outputs."""
    robot, terrain = episode.robot, episode.terrain
    meta = _meta(scenario, robot, terrain, episode.controller, episode.initial_truth,
                 loop.stroke, loop.wall_time)
    log = recorder.build(meta)
    metrics = compute_metrics(log, scenario.schedule, terrain)
    if loop.interrupted:
        metrics["interrupted"] = True
    result = EpisodeResult(log=log, metrics=metrics, scenario=scenario, terrain=terrain)
    if out_dir is not None:
        files = write_outputs(result, out_dir)
        result = EpisodeResult(log, metrics, scenario, terrain, files)
    return result


def _record(recorder: LogRecorder, tick: Tick, stats: Any, episode: EpisodeStepper) -> None:
    truth = tick.truth
    events = [(e.time, e.leg, e.kind) for e in episode.controller.drain_events()]
    recorder.record(
        events=events,
        phase=list(stats.phases),
        foot_targets_in_body=tick.action.feet_in_body,
        joint_targets=tick.action.joints,
        joints_measured=episode.measured_joints(tick.sensors),
        catches=stats.catches,
        aborts=stats.aborts,
        time=truth.time,
        body_xyz=truth.body_to_world[:3, 3].copy(),
        body_rpy=matrix_to_rpy(truth.body_to_world[:3, :3]),
        com_xyz=truth.com_in_world,
        feet_in_world=truth.feet_in_world,
        contact=truth.contact,
        stance=tick.action.stance,
        margin=truth.stability_margin,
        fallen=truth.fallen,
        violation=truth.workspace_violation,
        command_index=tick.command_index,
        steps=stats.steps,
        retries=stats.retries,
        escapes=stats.escapes,
        escaping=stats.escaping,
    )


def _meta(
    scenario: Scenario, robot: Any, terrain: Any, controller: Any, truth0: Any, stroke: float,
    wall_time: float,
) -> dict[str, Any]:
    cfg = scenario.controller
    commands = [
        {"t": t, "radius": c.radius, "crab": c.crab, "max_speed": c.max_speed,
         "max_yaw_rate": c.max_yaw_rate}
        for t, c in zip(scenario.schedule.times, scenario.schedule.commands, strict=True)
    ]
    return {
        "leg_names": list(robot.leg_names),
        "commands": commands,
        "characteristic_length": robot.characteristic_length,
        "control_dt": scenario.control_dt,
        "speed": cfg.speed,
        "stroke": stroke,
        "swing_time": cfg.swing_time,
        "swing_duration": controller.swing_duration,
        "stability_margin": cfg.stability_margin,
        "robot": robot.name,
        "terrain": terrain.describe() if hasattr(terrain, "describe") else None,
        "sim": scenario.sim,
        "seed": scenario.seed,
        "wall_time_s": wall_time,
        "initial_body_xyz": [float(v) for v in truth0.body_to_world[:3, 3]],
        "initial_body_rpy": [float(v) for v in matrix_to_rpy(truth0.body_to_world[:3, :3])],
        # The stance the controller walked with (chosen or overridden), for the record.
        "stance": stance_record(robot),
    }
