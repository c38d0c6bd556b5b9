"""The sense-act loop of one episode, one control tick at a time.

Every caller that runs a robot (``run_episode``, the benchmarks, sweeps, live driving) steps
it here, so the loop is written once: observe the sensors, look up the command in force (or
take one given by a driver), let the controller act, send the action, step the simulator,
read the ground truth (for logging only; the controller never sees it).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from freegait.command import DrivingCommand
from freegait.controller import FreeGaitController
from freegait.interface import Action, GroundTruth, Observation, Sensors, Simulator, Terrain
from freegait.robot.model import RobotModel

if TYPE_CHECKING:
    from freegait.scenario import Scenario

Array = NDArray[np.float64]

#: Phases of a tick, in order, as :class:`PhaseClock` marks them.
PHASES = ("observe", "control", "apply", "step", "truth")


@dataclass(frozen=True)
class Tick:
    """What one control tick saw and did.

    Attributes:
        index: tick number, from 0.
        command_index: index of the command in the scenario's schedule (-1: given by a driver).
        command: the driving command in force.
        sensors: what the controller read.
        action: what it wrote.
        truth: the ground truth after the step.
    """

    index: int
    command_index: int
    command: DrivingCommand
    sensors: Sensors
    action: Action
    truth: GroundTruth


PhaseClock = Callable[[str], None]


class EpisodeStepper:
    """A scenario's robot, terrain, simulator and controller, reset and ready to step.

    Args:
        scenario: what to run.
        make_simulator: ``(scenario, robot, terrain) -> Simulator``; default
            :func:`freegait.run.make_simulator`.
    """

    def __init__(
        self,
        scenario: Scenario,
        make_simulator: Callable[[Scenario, RobotModel, Terrain], Simulator] | None = None,
    ) -> None:
        if make_simulator is None:
            from freegait.run import make_simulator as default

            make_simulator = default
        self.scenario = scenario
        self.robot = scenario.build_robot()
        self.terrain: Terrain = scenario.build_terrain()
        self.schedule = scenario.schedule
        self.sim = make_simulator(scenario, self.robot, self.terrain)
        self.controller = FreeGaitController(
            self.robot, scenario.controller.with_feet(self.sim.foot_radius)
        )
        self.ticks = 0
        self.initial_truth = self.reset()

    def reset(self) -> GroundTruth:
        """Put the robot back in its initial stance; returns the ground truth there."""
        self.sim.reset(self.scenario.initial_feet(self.robot))
        self.controller.reset(self.sim.observe())
        self.ticks = 0
        return self.sim.truth()

    def step(
        self, command: DrivingCommand | None = None, clock: PhaseClock | None = None
    ) -> Tick:
        """One control tick; ``command`` overrides the schedule (a live driver).

        ``clock``, when given, is called with each phase's name as that phase ends
        (:data:`PHASES`), for benchmarks.
        """
        sensors = self.sim.observe()
        if clock is not None:
            clock("observe")
        if command is None:
            index = self.schedule.index_at(sensors.time)
            command = self.schedule.commands[index]
        else:
            index = -1
        action = self.controller.step(Observation(sensors, command))
        if clock is not None:
            clock("control")
        self.sim.apply(action)
        if clock is not None:
            clock("apply")
        self.sim.step()
        if clock is not None:
            clock("step")
        truth = self.sim.truth()
        if clock is not None:
            clock("truth")
        tick = Tick(self.ticks, index, command, sensors, action, truth)
        self.ticks += 1
        return tick

    def measured_joints(self, sensors: Sensors) -> Array:
        """Joint angles [rad] (n, 3) as the encoders read them: the simulator's own, or the
        inverse kinematics of the sensed feet."""
        read = getattr(self.sim, "joint_positions", None)
        if callable(read):
            return np.asarray(read(), dtype=float).reshape(self.robot.n_legs, 3)
        joints, _ = self.robot.ik(sensors.feet_in_body)
        return joints

    def describe(self) -> dict[str, Any]:
        """The terrain's description, when it has one (for logs)."""
        describe = getattr(self.terrain, "describe", None)
        return describe() if describe is not None else {}
