"""Robot models: legs, kinematics, references and workspaces."""

from freegait.robot.builtin import (
    BUILTIN_ROBOTS,
    builtin_robot,
    hexapod,
    octopod,
    quadruped,
    ring_robot,
)
from freegait.robot.leg import LegArrays, LegGeometry
from freegait.robot.model import LegSpec, RobotModel
from freegait.robot.workspace import CylinderWorkspaces

__all__ = [
    "BUILTIN_ROBOTS",
    "CylinderWorkspaces",
    "LegArrays",
    "LegGeometry",
    "LegSpec",
    "RobotModel",
    "builtin_robot",
    "hexapod",
    "octopod",
    "quadruped",
    "ring_robot",
]
