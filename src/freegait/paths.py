"""Commanded paths: where each command segment asks the body centre to go.

The commanded path of each command segment starts from the body pose at which that command
took effect (the pose logged on the tick before the segment's first tick; for the first
segment the pose after reset, ``meta["initial_body_xyz"]`` / ``meta["initial_body_rpy"]``,
when the log has it). From that pose ``(x0, y0, yaw0)`` the path is:

- straight (``radius = +-inf``): the ray from ``(x0, y0)`` in world direction ``yaw0 + crab``;
- arc: the circle of radius ``|radius|`` about the turning centre ``o`` (eq. 1) placed in the
  world by the start pose;
- turn on the spot (``radius = 0``) or a command that allows no motion (a stop): the point
  ``(x0, y0)``.

The heading the path asks for is ``yaw0`` on straight lines and stops, and ``yaw0`` plus the
angle swept about the turning centre on arcs; spot turns ask for no particular heading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from freegait.command import CommandSchedule, DrivingCommand
from freegait.log import EpisodeLog

Array = NDArray[np.float64]


@dataclass(frozen=True)
class SegmentPath:
    """The commanded path of one command segment, in the world ground plane.

    Attributes:
        index: the command's index in the schedule.
        kind: ``"line"`` (a ray), ``"arc"`` (a circle) or ``"point"`` (spot turn or stop).
        first, last: first and last log tick of the segment (inclusive).
        start_xy: body centre [m] where the segment began.
        start_yaw: body yaw [rad] where the segment began.
        direction: unit world direction of the ray (``"line"``), else zeros.
        centre: turning centre [m] in the world (``"arc"``), else ``start_xy``.
        radius: circle radius [m] (``"arc"``), else 0.
        spot_turn: the command turns on the spot (heading not tracked).
    """

    index: int
    kind: str
    first: int
    last: int
    start_xy: Array
    start_yaw: float
    direction: Array
    centre: Array
    radius: float
    spot_turn: bool

    def distance(self, xy: Array) -> Array:
        """Closed-form distance [m] of points (k, 2) from this path."""
        d = np.asarray(xy, dtype=float) - self.start_xy
        if self.kind == "line":
            along = np.maximum(d @ self.direction, 0.0)
            return np.hypot(*(d - along[:, None] * self.direction).T)
        if self.kind == "arc":
            r = np.hypot(*(np.asarray(xy, dtype=float) - self.centre).T)
            return np.abs(r - self.radius)
        return np.hypot(*d.T)

    def swept_angle(self, xy: Array) -> Array:
        """Signed angle [rad] about the centre from the start point to each point (arcs)."""
        a = self.start_xy - self.centre
        b = np.asarray(xy, dtype=float) - self.centre
        cross = a[0] * b[:, 1] - a[1] * b[:, 0]
        dot = a[0] * b[:, 0] + a[1] * b[:, 1]
        return np.arctan2(cross, dot)

    def heading(self, xy: Array) -> Array | None:
        """The path's heading [rad] at the points closest to ``xy``; None for spot turns."""
        if self.spot_turn:
            return None
        if self.kind == "arc":
            return self.start_yaw + self.swept_angle(xy)
        return np.full(len(xy), self.start_yaw)


def can_move(command: DrivingCommand, length: float, speed: float = math.inf) -> bool:
    """Whether ``command`` lets the body move at all (a stop, or a zero cap, does not)."""
    return command.progress_rate_limit(length, speed) > 0.0


def characteristic_length_of(log: EpisodeLog) -> float:
    """The robot's characteristic length ``L`` [m] from the log's metadata."""
    value = log.meta.get("characteristic_length")
    if value is None:
        raise ValueError("log.meta needs characteristic_length [m] for metrics")
    return float(value)


def initial_pose(log: EpisodeLog) -> tuple[Array, float] | None:
    """The planar body pose after reset, ``(xy [m], yaw [rad])``, if the log has it."""
    xyz, rpy = log.meta.get("initial_body_xyz"), log.meta.get("initial_body_rpy")
    if xyz is None or rpy is None:
        return None
    return np.asarray(xyz, dtype=float)[:2], float(rpy[2])


def segment_paths(log: EpisodeLog, schedule: CommandSchedule) -> list[SegmentPath]:
    """The commanded path of every command segment that appears in the log."""
    length = characteristic_length_of(log)
    speed = float(log.meta.get("speed", math.inf))
    xy = log.body_xyz[:, :2]
    yaw = log.body_rpy[:, 2]
    idx = np.asarray(log.command_index)
    out: list[SegmentPath] = []
    if len(idx) == 0:
        return out
    # Segment boundaries: wherever the command index changes.
    starts = np.flatnonzero(np.r_[True, idx[1:] != idx[:-1]])
    ends = np.r_[starts[1:] - 1, len(idx) - 1]
    initial = initial_pose(log)
    for first, last in zip(starts, ends, strict=True):
        k = int(idx[first])
        cmd = schedule.commands[k]
        if first > 0:
            p0, yaw0 = xy[first - 1].copy(), float(yaw[first - 1])
        elif initial is not None:
            p0, yaw0 = initial
        else:
            p0, yaw0 = xy[0].copy(), float(yaw[0])
        spot = cmd.radius == 0.0
        zeros = np.zeros(2)
        if not can_move(cmd, length, speed) or spot:
            out.append(
                SegmentPath(k, "point", int(first), int(last), p0, yaw0, zeros, p0, 0.0, spot)
            )
        elif math.isinf(cmd.radius):
            heading = yaw0 + cmd.crab
            direction = np.array([math.cos(heading), math.sin(heading)])
            out.append(
                SegmentPath(k, "line", int(first), int(last), p0, yaw0, direction, p0, 0.0, False)
            )
        else:
            ox, oy = cmd.turning_centre
            c, s = math.cos(yaw0), math.sin(yaw0)
            centre = p0 + np.array([c * ox - s * oy, s * ox + c * oy])
            out.append(
                SegmentPath(
                    k, "arc", int(first), int(last), p0, yaw0, zeros, centre, abs(cmd.radius), False
                )
            )
    return out
