"""The free-gait controller of Porta and Celaya: AEPs, gait pattern, balance, swing."""

from freegait.controller.config import BALANCE_MODES, ControllerConfig
from freegait.controller.controller import ControllerStats, FreeGaitController
from freegait.interface import Action, Observation, Sensors

__all__ = [
    "BALANCE_MODES",
    "Action",
    "ControllerConfig",
    "ControllerStats",
    "FreeGaitController",
    "Observation",
    "Sensors",
]
