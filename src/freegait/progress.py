"""How far the body really got: a jitter-free distance, stalls, and progress per command.

All three read the body pose in the ground plane, sampled at the pose after reset (when the
log has it) and after every control tick. Progress is measured in the units of
:meth:`DrivingCommand.twist`: metres along a line, ``L`` times the angle on a spot turn,
with ``L`` the robot's characteristic length (README, "Metrics", has the same definitions
for readers).

- **Distance** (:func:`resampled_length`): the path length of the body centre resampled in
  space: a vertex every time the body gets :data:`DISTANCE_STEP_M` from the previous vertex,
  and the final pose. Jitter or sway smaller than that, peak to peak, adds nothing; a
  straight walk counts in full; an arc of radius ``R`` is shortened by the relative amount
  ``(step / 2R)^2 / 6`` (1e-3 at ``R = 0.4 m``).
- **Stall** (:func:`stall_mask`): a sliding window of :data:`STALL_WINDOW_S` lying inside
  moving commands (every tick of it under a command that lets the body move) in which the
  body makes less than :data:`STALL_PROGRESS_M` of progress *along the commands in force*
  (:func:`commanded_progress`, summed over the window's ticks): walking, arcing or turning
  as asked counts (``|dxy|`` on a line, ``L |dyaw|`` on a spot turn), while drift the
  command did not ask for (sliding sideways, yawing on a straight line) and motion back and
  forth do not. A stretch of moving commands shorter than the window is judged as one
  window, with the threshold scaled by its length. The ticks covered by stalled windows are
  stalled.
- **Segment progress** (:func:`segment_progress`): per command, progress along the command
  is ``s = |v| a + L^2 w dyaw``, with ``(v, w)`` the command's unit twist
  (``|v|^2 + L^2 w^2 = 1``), ``a`` the advance along the commanded path (along the ray, or
  the radius times the angle swept about the turning centre) and ``dyaw`` the net yaw change:
  exactly the progress the command's motion would have made. The command *asks for* its
  progress rate limit (the controller speed, and the command's own speed and yaw-rate caps)
  times the segment's duration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from freegait.command import DrivingCommand
from freegait.geometry import planar_exp

Array = NDArray[np.float64]

#: Length [s] of the sliding window a stall is judged over.
STALL_WINDOW_S = 4.0
#: Progress [m] (``|dxy| + L |dyaw|``) below which a window is stalled.
STALL_PROGRESS_M = 0.05
#: Spacing [m] of the vertices of the resampled path whose length is ``distance_m``.
DISTANCE_STEP_M = 0.05


@dataclass(frozen=True)
class PoseSamples:
    """Planar body poses at sample times, and the command in force between samples.

    Attributes:
        xy: (S, 2) body centre [m] in the world.
        yaw: (S,) body yaw [rad], unwrapped.
        command: (S - 1,) index of the command in force from sample ``i`` to ``i + 1``.
        first_tick: log tick of sample 0 (``-1``: the pose after reset).
    """

    xy: Array
    yaw: Array
    command: NDArray[np.int64]
    first_tick: int


def pose_samples(
    xy: Array, yaw: Array, command_index: NDArray[np.int64],
    initial: tuple[Array, float] | None,
) -> PoseSamples:
    """Samples from the logged ticks, preceded by the pose after reset when known."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    yaw = np.asarray(yaw, dtype=float).reshape(-1)
    command = np.asarray(command_index, dtype=np.int64).reshape(-1)
    if initial is not None:
        xy = np.vstack([np.asarray(initial[0], dtype=float)[None, :2], xy])
        yaw = np.r_[float(initial[1]), yaw]
        return PoseSamples(xy, np.unwrap(yaw), command, -1)
    return PoseSamples(xy, np.unwrap(yaw) if len(yaw) else yaw, command[1:], 0)


def resampled_length(xy: Array, step: float = DISTANCE_STEP_M) -> float:
    """Length [m] of the path through the points where ``xy`` (k, 2) first gets ``step``
    from the previous such point (starting at ``xy[0]``), and the last point."""
    pts = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(pts) < 2:
        return 0.0
    xs, ys = pts[:, 0].tolist(), pts[:, 1].tolist()
    ax, ay = xs[0], ys[0]
    total = 0.0
    step2 = step * step * (1.0 - 1e-9)  # a vertex exactly one step away counts
    for x, y in zip(xs, ys, strict=True):  # a Python loop over floats: fast enough, exact
        d2 = (x - ax) ** 2 + (y - ay) ** 2
        if d2 >= step2:
            total += math.sqrt(d2)
            ax, ay = x, y
    return total + math.hypot(xs[-1] - ax, ys[-1] - ay)


def commanded_progress(samples: PoseSamples, twists: Array, length: float) -> Array:
    """Progress [m] along the command in force, per interval between samples.

    The body's motion over each interval, ``(dx, dy)`` in the body frame at its start and
    ``dyaw``, projected on the command's unit twist ``(vx, vy, w)`` with the metric of
    :meth:`DrivingCommand.twist` (``|v|^2 + L^2 w^2``): ``vx dx + vy dy + L^2 w dyaw``.
    Motion the command did not ask for (sliding sideways, yawing on a straight line) adds
    nothing, and motion back and forth cancels.

    Args:
        samples: the poses.
        twists: (K, 3) unit twist of every command index.
        length: the characteristic length ``L`` [m].
    """
    if len(samples.command) == 0:
        return np.zeros(0)
    d = np.diff(samples.xy, axis=0)
    yaw = samples.yaw[:-1]
    c, s = np.cos(yaw), np.sin(yaw)
    dx, dy = c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]  # in the body frame
    tw = np.asarray(twists, dtype=float)[samples.command]
    out: Array = tw[:, 0] * dx + tw[:, 1] * dy + length * length * tw[:, 2] * np.diff(samples.yaw)
    return out


def _runs(mask: NDArray[np.bool_]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Starts and (exclusive) ends of the runs of True in ``mask``."""
    edges = np.flatnonzero(np.diff(np.r_[0, np.asarray(mask, dtype=np.int8), 0]))
    return edges[::2], edges[1::2]


def longest_run(mask: NDArray[np.bool_]) -> int:
    """Length of the longest run of True in ``mask`` (0 when there is none)."""
    starts, ends = _runs(mask)
    return int(np.max(ends - starts)) if len(starts) else 0


def stall_mask(
    samples: PoseSamples, twists: Array, moving: NDArray[np.bool_], dt: float, length: float,
    window_s: float = STALL_WINDOW_S, threshold: float = STALL_PROGRESS_M,
) -> NDArray[np.bool_]:
    """Which intervals between samples lie in a stalled window.

    Args:
        samples: the poses.
        twists: (K, 3) unit twist of every command index.
        moving: (K,) whether each command lets the body move.
        dt: time [s] between samples.
        length: the characteristic length ``L`` [m].
    """
    n = len(samples.command)
    stalled = np.zeros(n + 1, dtype=np.int64)
    if n == 0:
        return np.zeros(0, dtype=bool)
    inside = np.asarray(moving, dtype=bool)[samples.command]
    total = np.r_[0.0, np.cumsum(commanded_progress(samples, twists, length))]
    width = max(1, round(window_s / dt))
    blocked = np.r_[0, np.cumsum(~inside)]
    if width <= n:
        starts = np.arange(n - width + 1)
        ok = blocked[starts + width] == blocked[starts]
        low = total[starts + width] - total[starts] < threshold
        hit = starts[ok & low]
        np.add.at(stalled, hit, 1)
        np.add.at(stalled, hit + width, -1)
    for a, e in zip(*_runs(inside), strict=True):
        # Too short for a window: judged whole, with the threshold scaled.
        if e - a < width and total[e] - total[a] < threshold * (e - a) / width:
            stalled[a] += 1
            stalled[e] -= 1
    return np.cumsum(stalled)[:n] > 0


@dataclass(frozen=True)
class SegmentProgress:
    """What one command asked for and what the body achieved under it.

    Attributes:
        asked_progress_m: the command's progress rate limit times the segment's duration
            (None if the controller speed is unknown).
        achieved_progress_m: progress made along the command (module docstring).
        commanded_displacement_m, commanded_yaw_rad: net displacement [m] and yaw change
            [rad] of the body had it moved exactly as asked.
        achieved_displacement_m, achieved_yaw_rad: the net displacement and yaw change.
    """

    asked_progress_m: float | None
    achieved_progress_m: float
    commanded_displacement_m: float | None
    commanded_yaw_rad: float | None
    achieved_displacement_m: float
    achieved_yaw_rad: float

    @property
    def share(self) -> float | None:
        """Achieved over asked progress (None when nothing was asked)."""
        asked = self.asked_progress_m
        return None if asked is None or asked <= 0.0 else self.achieved_progress_m / asked


def segment_progress(
    command: DrivingCommand, length: float, speed: float, duration: float,
    advance: float, achieved_xy: Array, achieved_yaw: float,
) -> SegmentProgress:
    """Asked and achieved progress of one command segment.

    Args:
        command: the command in force.
        length: the characteristic length ``L`` [m].
        speed: the controller's speed limit [m/s] (progress rate).
        duration: the segment's duration [s].
        advance: advance [m] along the commanded path (signed, forward positive).
        achieved_xy: net displacement [m] of the body centre (2,).
        achieved_yaw: net yaw change [rad].
    """
    vx, vy, omega = command.twist(length)
    achieved = math.hypot(vx, vy) * advance + length * length * omega * achieved_yaw
    rate = command.progress_rate_limit(length, speed)
    if math.isfinite(rate):
        asked = rate * duration
        angle, moved = planar_exp((vx, vy, omega), asked)
        cmd_disp, cmd_yaw = float(np.hypot(*moved)), float(angle)
    else:
        asked, cmd_disp, cmd_yaw = None, None, None
    return SegmentProgress(
        asked_progress_m=asked,
        achieved_progress_m=float(achieved),
        commanded_displacement_m=cmd_disp,
        commanded_yaw_rad=cmd_yaw,
        achieved_displacement_m=float(np.hypot(*np.asarray(achieved_xy, dtype=float))),
        achieved_yaw_rad=float(achieved_yaw),
    )
