"""What a driving command means for the legs: the unit twist, the stroke and the AEPs.

Recomputed only when the command changes (paper section 3, eq. 1-2).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from freegait.command import DrivingCommand
from freegait.controller.aep import intended_aep, max_stroke
from freegait.robot.workspace import CylinderWorkspaces

Array = NDArray[np.float64]

#: Footholds are chosen this far [m] inside the workspace wall.
INSIDE_WALL_M = 1e-3


def stroke_for(
    command: DrivingCommand,
    refs: Array,
    workspaces: CylinderWorkspaces,
    length: float,
    stroke_fraction: float,
) -> float:
    """Stroke [m] of progress for a command: the workspace-fitted gamma, scaled."""
    twist = command.twist(length)
    return stroke_fraction * max_stroke(refs[:, :2], workspaces.radius - INSIDE_WALL_M, twist)


@dataclass(frozen=True)
class CommandPlan:
    """A command turned into what the roles use.

    Attributes:
        command: the driving command.
        twist: unit twist ``(vx, vy, omega)`` of the command (progress in [m]).
        rate: largest progress rate [m/s] (0 for a stop or caps that allow no motion).
        stroke: progress [m] of one stroke (0 for a stop).
        aep: (n, 3) intended anterior extreme positions [m] in the body frame.
    """

    command: DrivingCommand
    twist: Array
    rate: float
    stroke: float
    aep: Array

    @classmethod
    def build(
        cls,
        command: DrivingCommand,
        refs: Array,
        workspaces: CylinderWorkspaces,
        length: float,
        speed: float,
        stroke_fraction: float,
    ) -> CommandPlan:
        twist = command.twist(length)
        rate = command.progress_rate_limit(length, speed)
        if command.is_stop:
            return cls(command, twist, rate, 0.0, refs.copy())
        stroke = stroke_for(command, refs, workspaces, length, stroke_fraction)
        return cls(command, twist, rate, stroke, intended_aep(refs, twist, stroke))

    @cached_property
    def twist_floats(self) -> tuple[float, float, float]:
        """:attr:`twist` as plain floats."""
        vx, vy, omega = (float(v) for v in self.twist)
        return vx, vy, omega

    @property
    def is_stop(self) -> bool:
        return self.command.is_stop

    @property
    def moving(self) -> bool:
        """The command asks the body to progress."""
        return self.rate > 0.0
