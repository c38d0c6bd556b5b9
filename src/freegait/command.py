"""Driving commands: a turning radius and a crab angle (paper eq. 1), or a twist.

A command fixes a *direction* of planar motion; how fast the robot goes along it is the
controller's business (its speed limit), optionally capped by the command itself
(``max_speed``, ``max_yaw_rate``), which is how a twist's magnitude is honoured.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from freegait import validation as v
from freegait.errors import ConfigError

#: Fields of one ``[[commands]]`` table (``crab`` may also be given as ``crab_deg``).
COMMAND_KEYS = ("t", "radius", "crab", "crab_deg", "vx", "vy", "wz", "max_speed",
                "max_yaw_rate", "stop")
_TWIST_KEYS = ("vx", "vy", "wz")
_ARC_KEYS = ("radius", "crab", "crab_deg")
_CAP_KEYS = ("max_speed", "max_yaw_rate")


@dataclass(frozen=True)
class DrivingCommand:
    """Turning radius and crab angle, as in the paper.

    Attributes:
        radius: signed turning radius [m]. ``inf`` (either sign) is a straight line; positive
            turns left (centre on the left), negative turns right; ``0.0`` turns on the spot
            counter-clockwise and ``-0.0`` clockwise.
        crab: crab angle [rad] between the body x axis and the direction of advance.
        max_speed: cap on the body centre's speed [m/s] (``inf``: the controller decides).
        max_yaw_rate: cap on the body's yaw rate [rad/s] (``inf``: the controller decides).
    """

    radius: float = math.inf
    crab: float = 0.0
    max_speed: float = math.inf
    max_yaw_rate: float = math.inf

    def __post_init__(self) -> None:
        v.real(self.radius, "radius", finite=False)
        v.angle_value(self.crab, "crab")
        for name in _CAP_KEYS:
            v.real(getattr(self, name), name, lo=0, finite=False)

    def _key(self) -> tuple[float, ...]:
        # The sign of a zero radius is the spot turn's direction, which == on floats ignores.
        return (self.radius, math.copysign(1.0, self.radius), self.crab, self.max_speed,
                self.max_yaw_rate)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, DrivingCommand):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    @classmethod
    def from_twist(cls, vx: float, vy: float, wz: float) -> DrivingCommand:
        """The command for a body twist: ``vx, vy`` [m/s] in the body frame, ``wz`` [rad/s].

        ``alpha = atan2(vy, vx)`` and ``r = |v| / wz``; the twist's magnitude becomes the caps
        ``max_speed = |v|`` and ``max_yaw_rate = |wz|``. A zero twist is :meth:`stop`.
        """
        for name, value in (("vx", vx), ("vy", vy), ("wz", wz)):
            v.real(value, name)
        speed = math.hypot(vx, vy)
        if speed == 0.0 and wz == 0.0:
            return cls.stop()
        crab = math.atan2(vy, vx) if speed > 0.0 else 0.0
        radius = math.copysign(speed / abs(wz), wz) if wz != 0.0 else math.inf
        return cls(
            radius=radius,
            crab=crab,
            max_speed=speed if speed > 0.0 else math.inf,
            max_yaw_rate=abs(wz) if wz != 0.0 else math.inf,
        )

    @classmethod
    def stop(cls) -> DrivingCommand:
        """Stand still: every cap is zero."""
        return cls(radius=math.inf, crab=0.0, max_speed=0.0, max_yaw_rate=0.0)

    @property
    def turning_centre(self) -> tuple[float, float]:
        """Turning centre ``o = r(-sin a, cos a)`` [m] in the body X-Y plane (eq. 1)."""
        return (-self.radius * math.sin(self.crab), self.radius * math.cos(self.crab))

    def twist(self, length: float) -> np.ndarray:
        """Unit twist ``(v_x, v_y, omega)`` of this command per metre of progress.

        Normalised so that ``|v|^2 + (length * omega)^2 = 1``, with ``length`` [m] a
        characteristic radius of the robot (the RMS distance of its reference feet from the
        body centre): straight lines move the body 1 m per metre of progress, spot turns move
        the feet about 1 m. This is the paper's rotation ``M(gamma)`` reparameterised so that
        ``r = inf`` and ``r = 0`` are ordinary points of one formula.
        """
        if length <= 0:
            raise ConfigError("length", f"must be > 0, got {length!r}")
        r = self.radius
        if math.isinf(r):
            scale, omega = 1.0, 0.0
        else:
            norm = math.hypot(r, length)
            scale, omega = abs(r) / norm, math.copysign(1.0, r) / norm
        return np.array([scale * math.cos(self.crab), scale * math.sin(self.crab), omega])

    def progress_rate_limit(self, length: float, speed: float) -> float:
        """Largest progress rate [m/s] allowed by the controller ``speed`` and the caps."""
        vx, vy, omega = self.twist(length)
        rate = speed
        body_speed = math.hypot(vx, vy)
        if body_speed > 1e-12:
            rate = min(rate, self.max_speed / body_speed)
        if abs(omega) > 1e-12:
            rate = min(rate, self.max_yaw_rate / abs(omega))
        return rate

    @property
    def is_stop(self) -> bool:
        """True when the caps forbid any motion along this command."""
        return self.max_speed == 0.0 and self.max_yaw_rate == 0.0


@dataclass(frozen=True)
class CommandSchedule:
    """Commands taking effect at given times [s], sorted; the first must start at 0."""

    times: tuple[float, ...]
    commands: tuple[DrivingCommand, ...]

    def __post_init__(self) -> None:
        if len(self.times) != len(self.commands) or not self.times:
            raise ConfigError("commands", "need at least one command, each with a time t")
        if self.times[0] != 0.0:
            raise ConfigError(
                "commands[0].t", f"the first command must start at t = 0, got {self.times[0]!r}"
            )
        for i, (a, b) in enumerate(zip(self.times, self.times[1:], strict=False)):
            if not b > a:
                raise ConfigError(
                    f"commands[{i + 1}].t", f"times must increase, got {a!r} then {b!r}"
                )

    @classmethod
    def constant(cls, command: DrivingCommand) -> CommandSchedule:
        return cls((0.0,), (command,))

    @classmethod
    def from_pairs(cls, pairs: Sequence[tuple[float, DrivingCommand]]) -> CommandSchedule:
        return cls(tuple(float(t) for t, _ in pairs), tuple(c for _, c in pairs))

    def index_at(self, t: float) -> int:
        """Index of the command in force at time ``t`` [s]."""
        return max(0, bisect_right(self.times, t) - 1)

    def at(self, t: float) -> DrivingCommand:
        """The command in force at time ``t`` [s]."""
        return self.commands[self.index_at(t)]


# ---- the [[commands]] tables of a scenario ------------------------------------------------
def command_from_table(raw: object, where: str) -> tuple[float, DrivingCommand]:
    """The start time [s] and command of one ``[[commands]]`` table at field path ``where``.

    Exactly one form: ``radius`` and ``crab`` (or ``crab_deg``) with optional caps, a twist
    ``vx, vy, wz``, or ``stop = true``.
    """
    f = v.Fields(raw, where, COMMAND_KEYS)
    t = f.real("t", v.Fields.REQUIRED, lo=0, hint="every command needs its start time t [s]")
    arc = [k for k in _ARC_KEYS if k in f]
    twist = [k for k in _TWIST_KEYS if k in f]
    caps = [k for k in _CAP_KEYS if k in f]
    if f.boolean("stop", False):
        given = arc + twist + caps
        if given:
            raise ConfigError(f.path(given[0]),
                              "contradicts stop = true; a stop takes no other fields")
        return t, DrivingCommand.stop()
    if arc and twist:
        raise ConfigError(
            f.path(arc[0]),
            f"contradicts {f.path(twist[0])}; give either radius and crab, or vx, vy and wz",
        )
    if twist:
        if caps:
            raise ConfigError(
                f.path(caps[0]),
                "not allowed with vx, vy, wz: the twist's magnitude already caps the speed",
            )
        vx, vy, wz = (f.real(k, 0.0) for k in _TWIST_KEYS)
        return t, DrivingCommand.from_twist(vx, vy, wz)
    if not arc:
        raise ConfigError(where, "needs radius (and crab), or vx, vy, wz, or stop = true; "
                                 "none given")
    return t, DrivingCommand(
        radius=f.real("radius", math.inf, finite=False),
        crab=f.angle("crab", 0.0),
        max_speed=f.real("max_speed", math.inf, finite=False, lo=0),
        max_yaw_rate=f.real("max_yaw_rate", math.inf, finite=False, lo=0),
    )


def schedule_from_tables(raw: Any, where: str = "commands") -> CommandSchedule:
    """The schedule of a scenario's ``[[commands]]`` list (times from 0, increasing)."""
    if raw is None:
        raise ConfigError(where, "missing; give at least one [[commands]] table with t = 0")
    if not isinstance(raw, list) or not raw:
        raise ConfigError(where, "must be one or more [[commands]] tables")
    pairs = [command_from_table(c, v.join(where, i)) for i, c in enumerate(raw)]
    if pairs[0][0] != 0.0:
        raise ConfigError(
            f"{where}[0].t", f"the first command must start at t = 0, got {pairs[0][0]}"
        )
    for i in range(1, len(pairs)):
        if not pairs[i][0] > pairs[i - 1][0]:
            raise ConfigError(
                f"{where}[{i}].t",
                f"times must increase; got {pairs[i - 1][0]} then {pairs[i][0]}",
            )
    return CommandSchedule.from_pairs(pairs)
