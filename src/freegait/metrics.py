"""Episode metrics: what ``metrics.json`` holds, computed from the per-tick log.

Every metric is measured over the whole episode, start transient included. Tracking and
heading errors are measured against each command segment's commanded path
(:mod:`freegait.paths`; spot turns are left out of ``heading_error_max_rad``); distance,
stalls and per-command progress are defined in :mod:`freegait.progress`. An episode is a
success when it neither falls nor stalls (:func:`success`)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from freegait.command import CommandSchedule, DrivingCommand
from freegait.footing import hole_stance_metrics
from freegait.geometry import wrap_angle
from freegait.log import EpisodeLog
from freegait.paths import (
    SegmentPath,
    can_move,
    characteristic_length_of,
    initial_pose,
    segment_paths,
)
from freegait.progress import (
    PoseSamples,
    longest_run,
    pose_samples,
    resampled_length,
    segment_progress,
    stall_mask,
)
from freegait.stability import energy_margin, longitudinal_margin
from freegait.transitions import TRANSITION_KEYS, transition_metrics

Array = NDArray[np.float64]

#: ``stalled`` is ``longest_stall_s >= STALLED_AFTER_S`` [s].
STALLED_AFTER_S = 3.0

#: The keys of :func:`compute_metrics`, in output order.
METRIC_KEYS = (
    "sim_time_s",
    "wall_time_s",
    "ticks",
    "distance_m",
    "displacement_m",
    "mean_speed_mps",
    "yaw_change_rad",
    "tracking_error_max_m",
    "heading_error_max_rad",
    "falls",
    "min_stability_margin_m",
    "mean_stability_margin_m",
    "no_support_ticks",
    "longitudinal_margin_min_m",
    "energy_margin_min_m",
    "steps",
    "foothold_retries",
    "workspace_violations",
    "deadlock_escapes",
    "catches",
    "swing_aborts",
    "rightings",
    "longest_swing_s",
    "duty_factor",
    "stalled",
    "stall_time_s",
    "longest_stall_s",
    "commands",
    "tripod_speed_mps",
    "speed_fraction",
    "segments",
    *TRANSITION_KEYS,
)


SUPPORT_HOLD_S = 0.03
"""A support set must hold this long [s] for its margins to count (no instantaneous dips)."""


def support_margins(log: EpisodeLog, schedule: CommandSchedule) -> tuple[Array, Array, Array]:
    """Per tick: longitudinal and energy stability margins [m], and whether they count.

    Margins are computed from the ground truth (feet in contact, centre of mass). A tick
    counts when its support set has held, or goes on holding, for at least
    :data:`SUPPORT_HOLD_S`: a leg landing and another lifting at the same instant, seen as a
    one-tick set in between, is not a dip. The direction of travel is the body heading plus
    the command's crab angle.
    """
    n = log.n_ticks
    longitudinal = np.full(n, np.nan)
    energy = np.full(n, np.nan)
    if n == 0:
        return longitudinal, energy, np.zeros(0, dtype=bool)
    contact = np.asarray(log.contact, dtype=bool)
    crab = np.array([schedule.commands[int(i)].crab for i in log.command_index])
    heading = log.body_rpy[:, 2] + crab
    for k in range(n):
        feet = log.feet_in_world[k][contact[k]]
        com = log.com_xyz[k]
        longitudinal[k] = longitudinal_margin(com, feet, (np.cos(heading[k]), np.sin(heading[k])))
        energy[k] = energy_margin(com, feet)
    # Runs of an unchanged support set; short runs do not count.
    dt = float(log.meta.get("control_dt", log.time[1] - log.time[0] if n > 1 else 0.01))
    change = np.r_[True, np.any(contact[1:] != contact[:-1], axis=1)]
    run_id = np.cumsum(change) - 1
    run_length = np.bincount(run_id)
    counts = run_length[run_id] * dt >= SUPPORT_HOLD_S - 1e-12
    return longitudinal, energy, counts


def _dt(log: EpisodeLog) -> float:
    dt = log.meta.get("control_dt")
    if dt is not None:
        return float(dt)
    return float(log.time[1] - log.time[0]) if log.n_ticks > 1 else 0.01


def _samples(log: EpisodeLog) -> PoseSamples:
    return pose_samples(log.body_xyz[:, :2], log.body_rpy[:, 2], log.command_index,
                        initial_pose(log))


def _moving(log: EpisodeLog, schedule: CommandSchedule, length: float) -> NDArray[np.bool_]:
    speed = float(log.meta.get("speed", math.inf))
    return np.array([can_move(c, length, speed) for c in schedule.commands], dtype=bool)


def stall_metrics(log: EpisodeLog, schedule: CommandSchedule) -> dict[str, Any]:
    """``stall_time_s``, ``longest_stall_s`` [s] and ``stalled`` (see :mod:`freegait.progress`)."""
    length = characteristic_length_of(log)
    dt = _dt(log)
    twists = np.array([c.twist(length) for c in schedule.commands])
    mask = stall_mask(_samples(log), twists, _moving(log, schedule, length), dt, length)
    longest = longest_run(mask) * dt
    return {
        "stall_time_s": float(np.count_nonzero(mask) * dt),
        "longest_stall_s": float(longest),
        "stalled": bool(longest >= STALLED_AFTER_S - 1e-9),
    }


def _advance(seg: SegmentPath, xy: Array, command: DrivingCommand) -> float:
    """Signed advance [m] along the segment's commanded path at the last of ``xy`` (k, 2)."""
    if seg.kind == "line":
        return float((xy[-1] - seg.start_xy) @ seg.direction)
    if seg.kind == "arc":
        swept = np.unwrap(np.r_[0.0, seg.swept_angle(xy)])[-1]
        return float(math.copysign(seg.radius, command.radius) * swept)
    return 0.0


def segments(log: EpisodeLog, schedule: CommandSchedule,
             paths: list[SegmentPath]) -> list[dict[str, Any]]:
    """Per command segment (``paths``, of :func:`segment_paths`): what it asked for and what
    the body achieved (README, Metrics)."""
    length = characteristic_length_of(log)
    speed = float(log.meta.get("speed", math.inf))
    dt = _dt(log)
    xy, yaw = log.body_xyz[:, :2], log.body_rpy[:, 2]
    out = []
    for seg in paths:
        cmd = schedule.commands[seg.index]
        pts = xy[seg.first : seg.last + 1]
        turned = np.unwrap(np.r_[seg.start_yaw, yaw[seg.first : seg.last + 1]])
        duration = (seg.last - seg.first + 1) * dt
        got = segment_progress(cmd, length, speed, duration, _advance(seg, pts, cmd),
                               pts[-1] - seg.start_xy, float(turned[-1] - turned[0]))
        moving = can_move(cmd, length, speed)
        out.append({
            "index": seg.index,
            "kind": "spot" if seg.spot_turn else (seg.kind if moving else "stop"),
            "start_s": float(log.time[seg.first] - dt),
            "duration_s": float(duration),
            "commanded_displacement_m": got.commanded_displacement_m,
            "commanded_yaw_rad": got.commanded_yaw_rad,
            "achieved_displacement_m": got.achieved_displacement_m,
            "achieved_yaw_rad": got.achieved_yaw_rad,
            "asked_progress_m": got.asked_progress_m,
            "achieved_progress_m": got.achieved_progress_m,
            "progress_share": got.share,
        })
    return out


def _last(values: Any) -> int | None:
    """The final value of a cumulative counter, or None when the log lacks it."""
    if values is None:
        return None
    return int(values[-1]) if len(values) else 0


def longest_swing_s(log: EpisodeLog) -> float:
    """Longest swing [s]: from a ``lift`` event to the leg's next ``touchdown`` or
    ``return`` (or the log's end) when the log has lift events, so that a touch-down and the
    next lift in the same tick stay two swings; else the longest time a leg spent out of
    support, from ``phase`` (non-zero) when logged, else from ``stance`` (False)."""
    events = log.events
    lifts = events[events["kind"] == "lift"] if len(events) else events
    if len(lifts):
        ends = events[np.isin(events["kind"], ("touchdown", "return"))]
        last = float(log.time[-1]) if log.n_ticks else 0.0
        longest = 0.0
        for leg in np.unique(lifts["leg"]):
            landed = np.sort(ends["time"][ends["leg"] == leg])
            for start in lifts["time"][lifts["leg"] == leg]:
                k = int(np.searchsorted(landed, start, side="right"))
                end = float(landed[k]) if k < len(landed) else last
                longest = max(longest, end - float(start))
        return longest
    swinging = log.swinging()
    if swinging.size == 0:
        return 0.0
    return float(max(longest_run(swinging[:, leg]) for leg in range(swinging.shape[1]))
                 * _dt(log))


def _tripod_speed(log: EpisodeLog) -> float | None:
    """Stroke over the swing's duration [m/s] (its nominal time where an older log has no
    duration), when the log's metadata has both."""
    stroke = log.meta.get("stroke")
    duration = log.meta.get("swing_duration", log.meta.get("swing_time"))
    if stroke is None or duration is None or float(duration) <= 0:
        return None
    return float(stroke) / float(duration)


def tracking_errors(log: EpisodeLog, paths: list[SegmentPath]) -> tuple[float, float]:
    """Largest distance [m] from the commanded ``paths`` (of :func:`segment_paths`), and
    largest heading error [rad]."""
    xy, yaw = log.body_xyz[:, :2], log.body_rpy[:, 2]
    tracking, heading_err = 0.0, 0.0
    for seg in paths:
        pts = xy[seg.first : seg.last + 1]
        tracking = max(tracking, float(np.max(seg.distance(pts))))
        ref_heading = seg.heading(pts)
        if ref_heading is not None:
            err = np.abs(wrap_angle(yaw[seg.first : seg.last + 1] - ref_heading))
            heading_err = max(heading_err, float(np.max(err)))
    return tracking, heading_err


def compute_metrics(
    log: EpisodeLog, schedule: CommandSchedule, terrain: Any = None
) -> dict[str, Any]:
    """The metrics of one episode (keys :data:`METRIC_KEYS`; meanings in the README).

    Args:
        log: the episode log; ``meta`` must hold ``characteristic_length`` [m], and may hold
            ``control_dt`` [s], ``wall_time_s``, ``speed`` [m/s] (the controller's speed
            limit), ``stroke`` [m] and ``swing_duration`` [s] (or ``swing_time``; for
            ``tripod_speed_mps``), and the pose after reset (``initial_body_xyz``,
            ``initial_body_rpy``).
        schedule: the commands the log's ``command_index`` refers to.
        terrain: the terrain, if known; adds ``terrain_kind`` and the supporting feet's
            time in holes (:func:`freegait.footing.hole_stance_metrics`).
    """
    paths = segment_paths(log, schedule)
    found: dict[str, Any] = {
        **_motion_metrics(log, paths),
        **_margin_metrics(log, schedule),
        **_counter_metrics(log),
        **stall_metrics(log, schedule),
        "commands": len(schedule.commands),
        "segments": segments(log, schedule, paths),
        **transition_metrics(log, paths, _dt(log)),
    }
    found.update(_speed_metrics(found["mean_speed_mps"], _tripod_speed(log)))
    metrics = {key: found[key] for key in METRIC_KEYS}
    if terrain is not None and hasattr(terrain, "kind"):
        metrics["terrain_kind"] = str(terrain.kind)
        metrics.update(hole_stance_metrics(log, terrain, _dt(log)))
    return metrics


def _motion_metrics(log: EpisodeLog, paths: list[SegmentPath]) -> dict[str, Any]:
    """Time, distance, displacement, speed, yaw change and tracking errors."""
    n = log.n_ticks
    dt = log.meta.get("control_dt")
    sim_time = float(n * dt) if dt is not None else float(log.time[-1] if n else 0.0)
    samples = _samples(log)
    distance = resampled_length(samples.xy)
    tracking, heading_err = tracking_errors(log, paths)
    return {
        "sim_time_s": sim_time,
        "wall_time_s": float(log.meta.get("wall_time_s", 0.0)),
        "ticks": int(n),
        "distance_m": distance,
        "displacement_m": float(np.hypot(*(samples.xy[-1] - samples.xy[0]))) if n else 0.0,
        "mean_speed_mps": distance / sim_time if sim_time > 0 else 0.0,
        "yaw_change_rad": float(samples.yaw[-1] - samples.yaw[0]) if n else 0.0,
        "tracking_error_max_m": tracking,
        "heading_error_max_rad": heading_err,
    }


def _margin_metrics(log: EpisodeLog, schedule: CommandSchedule) -> dict[str, Any]:
    """Falls, the static margin and the support-held longitudinal and energy margins."""
    n = log.n_ticks
    fallen = np.asarray(log.fallen, dtype=bool)
    margin = np.asarray(log.margin, dtype=float)
    finite_margin = margin[np.isfinite(margin)]
    longitudinal, energy, counts = support_margins(log, schedule)

    def held_min(values: Array) -> float | None:
        kept = values[counts]
        return float(np.min(kept)) if kept.size else None

    return {
        "falls": int(np.count_nonzero(fallen & ~np.r_[False, fallen[:-1]])) if n else 0,
        "min_stability_margin_m": float(np.min(margin)) if n else 0.0,
        # -inf marks ticks with no foot on the ground; they are counted, not averaged.
        "mean_stability_margin_m": float(np.mean(finite_margin)) if finite_margin.size else None,
        "no_support_ticks": int(n - finite_margin.size),
        "longitudinal_margin_min_m": held_min(longitudinal),
        "energy_margin_min_m": held_min(energy),
    }


def _counter_metrics(log: EpisodeLog) -> dict[str, Any]:
    """The controller's counters at the end, swings and the duty factor."""
    n = log.n_ticks
    return {
        "steps": int(log.steps[-1]) if n else 0,
        "foothold_retries": int(log.retries[-1]) if n else 0,
        "workspace_violations": int(np.count_nonzero(log.violation)),
        "deadlock_escapes": int(log.escapes[-1]) if n else 0,
        "catches": _last(log.catches),
        "swing_aborts": _last(log.aborts),
        "rightings": int(np.count_nonzero(log.events["kind"] == "righting")),
        "longest_swing_s": longest_swing_s(log),
        "duty_factor": float(np.mean(log.stance)) if n else 0.0,
    }


def _speed_metrics(mean_speed: float, tripod_speed: float | None) -> dict[str, Any]:
    """The tripod's speed and the mean speed's share of it."""
    return {
        "tripod_speed_mps": tripod_speed,
        "speed_fraction": (
            mean_speed / tripod_speed if tripod_speed is not None and tripod_speed > 0 else None
        ),
    }


def success(metrics: Mapping[str, Any] | None) -> bool:
    """Whether an episode succeeded: no fall and no stall.

    Every success rate (tests, sweeps, results) is this; ``metrics`` may come from
    :func:`compute_metrics` or from a ``metrics.json`` (None, e.g. a failed run, is not a
    success).
    """
    if metrics is None:
        return False
    return metrics.get("falls", 0) == 0 and not metrics.get("stalled", False)


def progress_ratios(
    metrics: Mapping[str, Any], reference: Mapping[str, Any]
) -> list[float | None]:
    """Per command segment, achieved progress over that of a reference run of the same
    scenario (e.g. MuJoCo over the kinematic simulator); None for segments that ask for no
    motion or where the reference made none.
    """
    ours, theirs = metrics["segments"], reference["segments"]
    if [s["index"] for s in ours] != [s["index"] for s in theirs]:
        raise ValueError("progress_ratios: the runs have different command segments")
    out: list[float | None] = []
    for a, b in zip(ours, theirs, strict=True):
        base = b["achieved_progress_m"]
        moving = a["kind"] != "stop" and base is not None and base > 0.0
        out.append(a["achieved_progress_m"] / base if moving else None)
    return out
