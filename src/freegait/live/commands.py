"""The live command source: key presses -> a driving command, as an operator steers.

Keys latch a direction rather than act while held (the MuJoCo viewer reports presses only,
never releases): *forward* sets the longitudinal part of the twist to +1, and pressing the
opposite key first brings it back to 0; the turn and crab keys do the same for the yaw rate
and the sideways velocity. The twist is ``level`` times the robot's limits (see
:func:`twist_limits`); *faster* and *slower* change ``level`` in steps of 0.25.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from freegait.command import DrivingCommand
from freegait.controller.config import ControllerConfig
from freegait.errors import ConfigError
from freegait.robot.model import RobotModel

#: Driving actions (change the command) and session actions (act on the session).
DRIVE_ACTIONS = (
    "forward", "back", "left", "right", "crab_left", "crab_right", "spot_left", "spot_right",
    "faster", "slower", "stop",
)
SESSION_ACTIONS = ("reset", "pause", "step")
ACTIONS = DRIVE_ACTIONS + SESSION_ACTIONS

#: Browser keys (``KeyboardEvent.key``, letters lower-cased) -> action.
WEB_KEYS: dict[str, str] = {
    "w": "forward", "ArrowUp": "forward",
    "s": "back", "ArrowDown": "back",
    "a": "left", "ArrowLeft": "left",
    "d": "right", "ArrowRight": "right",
    "q": "crab_left", "e": "crab_right",
    "z": "spot_left", "c": "spot_right",
    "+": "faster", "=": "faster", "-": "slower",
    " ": "stop", "x": "stop",
    "r": "reset", "p": "pause", "n": "step",
}

LEVEL_STEP = 0.25
DEFAULT_LEVEL = 0.5


@dataclass(frozen=True)
class TwistLimits:
    """Largest body twist the controller can follow.

    Attributes:
        speed: planar body speed [m/s] (the controller's ``speed``).
        yaw_rate: yaw rate [rad/s] of a turn on the spot at that progress rate,
            ``speed / L`` with ``L`` the robot's characteristic length [m].
    """

    speed: float
    yaw_rate: float


def twist_limits(robot: RobotModel, config: ControllerConfig) -> TwistLimits:
    """The robot's twist limits under ``config`` (see :class:`TwistLimits`)."""
    return TwistLimits(config.speed, config.speed / robot.characteristic_length)


def _toggle(value: float, sign: float) -> float:
    """Latch towards ``sign``: from the opposite direction to 0, otherwise to ``sign``."""
    return 0.0 if value * sign < 0 else sign


@dataclass
class CommandSource:
    """The operator's current twist as fractions of the limits, changed by actions.

    Attributes:
        limits: the twist limits the fractions scale.
        forward, sideways, turn: fractions in {-1, 0, 1} of vx, vy and wz.
        level: share of the limits used, in [0.25, 1].
    """

    limits: TwistLimits
    forward: float = 0.0
    sideways: float = 0.0
    turn: float = 0.0
    level: float = DEFAULT_LEVEL

    def apply(self, action: str) -> None:
        """Apply a driving action (one of :data:`DRIVE_ACTIONS`)."""
        if action not in DRIVE_ACTIONS:
            raise ConfigError("action", f"unknown; allowed: {', '.join(DRIVE_ACTIONS)}")
        if action in ("forward", "back"):
            self.forward = _toggle(self.forward, 1.0 if action == "forward" else -1.0)
        elif action in ("left", "right"):
            self.turn = _toggle(self.turn, 1.0 if action == "left" else -1.0)
        elif action in ("crab_left", "crab_right"):
            self.sideways = _toggle(self.sideways, 1.0 if action == "crab_left" else -1.0)
        elif action in ("spot_left", "spot_right"):
            self.forward = self.sideways = 0.0
            self.turn = 1.0 if action == "spot_left" else -1.0
        elif action == "faster":
            self.level = min(1.0, self.level + LEVEL_STEP)
        elif action == "slower":
            self.level = max(LEVEL_STEP, self.level - LEVEL_STEP)
        else:  # stop
            self.forward = self.sideways = self.turn = 0.0

    def twist(self) -> tuple[float, float, float]:
        """``(vx, vy, wz)`` [m/s, m/s, rad/s] in the body frame."""
        norm = max(1.0, math.hypot(self.forward, self.sideways))
        v = self.level * self.limits.speed / norm
        return (v * self.forward, v * self.sideways, self.level * self.limits.yaw_rate * self.turn)

    def command(self) -> DrivingCommand:
        """The driving command for the current twist (a stop when it is zero)."""
        return DrivingCommand.from_twist(*self.twist())


def describe_command(command: DrivingCommand) -> str:
    """One line for a display: radius and crab, the speed caps, or "stop"."""
    if command.is_stop:
        return "stop"
    if math.isinf(command.radius):
        path = f"straight, crab {math.degrees(command.crab):+.0f} deg"
    elif command.radius == 0.0:
        path = "spot turn " + ("left" if math.copysign(1.0, command.radius) > 0 else "right")
    else:
        path = f"radius {command.radius:+.2f} m, crab {math.degrees(command.crab):+.0f} deg"
    caps = []
    if math.isfinite(command.max_speed):
        caps.append(f"{command.max_speed:.2f} m/s")
    if math.isfinite(command.max_yaw_rate):
        caps.append(f"{command.max_yaw_rate:.2f} rad/s")
    return path + (f" (<= {', '.join(caps)})" if caps else "")
