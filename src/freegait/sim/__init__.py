"""Simulators behind one interface: kinematic (fast, exact) and MuJoCo (physics)."""

from freegait.interface import GroundTruth, Simulator
from freegait.sim.kinematic import KinematicSimulator

__all__ = ["GroundTruth", "KinematicSimulator", "Simulator"]
