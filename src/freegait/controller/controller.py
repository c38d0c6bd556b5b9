"""The free-gait controller: the paper's three sub-problems ordered into one control tick.

One tick, top to bottom (docs/controller.md has the map of files and equations):

1. sense: a new command is planned; feet that sensed contact while lowering become supports;
   lost footholds are re-stepped and the bearing feet are judged; the catch reflex watches
   for tipping;
2. decide lifts: the step rule (free gait, or a periodic baseline) lifts legs;
3. move the body: balance control gives the rigid step of the supporting feet; the deadlock
   monitor judges it; odometry integrates it;
4. advance swings: swinging feet move on, refused footholds are searched around;
5. act: foot targets and their joint targets from inverse kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from freegait.command import DrivingCommand
from freegait.controller.body import BodyMotion
from freegait.controller.config import ControllerConfig
from freegait.controller.deadlock import DeadlockMonitor
from freegait.controller.footholds import FootholdSearch
from freegait.controller.legs import Legs
from freegait.controller.odometry import Odometry
from freegait.controller.periodic import PeriodicGait
from freegait.controller.periodic_rule import PeriodicStepRule
from freegait.controller.plan import CommandPlan, stroke_for
from freegait.controller.reflexes import CatchReflex, LostFootholdReflex
from freegait.controller.step_rule import FreeStepRule, lags_and_distances, step_threshold
from freegait.controller.swing import SwingLimits, SwingPhase, advance
from freegait.geometry import rot_x, rot_y, transform_points
from freegait.interface import Action, Observation, Sensors
from freegait.robot.model import RobotModel
from freegait.stability import static_margin

Array = NDArray[np.float64]

#: Shares of the nominal swing: lifting takes its first quarter, and the transfer spans 80 %.
LIFT_SHARE = 0.25
TRANSFER_SHARE = 0.8
#: Margins [m] that keep swing heights strictly inside the workspace's bottom and top.
BOTTOM_MARGIN_M = 1e-4
TOP_MARGIN_M = 1e-3
_DOWN = np.array([0.0, 0.0, -1.0])


@dataclass(frozen=True)
class ControllerStats:
    """Counters and state for logs and metrics.

    Attributes:
        steps: completed swings.
        retries: footholds refused by the ground, and lost footholds re-stepped.
        escapes: deadlock escapes by trajectory-free balance.
        escaping: an escape is in progress.
        stroke: current stroke [m] of progress (the paper's gamma in progress units).
        phases: per leg ``"support"`` or the swing phase (``"lift"``, ``"transfer"``, ``"lower"``).
        catches: times the catch reflex lowered the swinging feet.
    """

    steps: int
    retries: int
    escapes: int
    escaping: bool
    stroke: float
    phases: tuple[str, ...]
    catches: int = 0


def gravity_in_body(roll: float, pitch: float) -> Array:
    """Gravity direction in the body frame from the IMU's roll and pitch [rad]."""
    gravity: Array = (rot_y(pitch) @ rot_x(roll)).T @ _DOWN
    return gravity


class FreeGaitController:
    """Porta and Celaya's free-gait controller for an n-legged robot.

    The controller reads only an :class:`Observation` (sensed feet, contacts, attitude, the
    driving command) and returns an :class:`Action` (foot and joint targets).
    """

    def __init__(self, robot: RobotModel, config: ControllerConfig | None = None) -> None:
        self.robot = robot
        self.config = cfg = config or ControllerConfig()
        refs = robot.references_in_body.copy()
        if cfg.body_height is not None:
            refs[:, 2] = -cfg.body_height
        self._refs = refs
        self._ws = robot.workspaces
        self._length = robot.characteristic_length
        straight = DrivingCommand()
        nominal = stroke_for(straight, refs, self._ws, self._length, cfg.stroke_fraction)
        self._limits = SwingLimits(
            swing_time=cfg.swing_time,
            vertical_speed=cfg.step_height / (LIFT_SHARE * cfg.swing_time),
            horizontal_speed=nominal / (TRANSFER_SHARE * cfg.swing_time),
            bottom_z=self._ws.centre[:, 2] - self._ws.z_below + BOTTOM_MARGIN_M,
            top_z=self._ws.centre[:, 2] + self._ws.z_above - TOP_MARGIN_M,
        )
        self._footholds = FootholdSearch(cfg, refs, self._ws, self._limits.top_z)
        self._step_rule: FreeStepRule | PeriodicStepRule = (
            FreeStepRule(cfg, robot.neighbours)
            if cfg.gait == "free"
            else PeriodicStepRule(
                PeriodicGait.build(cfg.gait, robot.n_legs, cfg.duty_factor), cfg.swing_time
            )
        )
        self._body = BodyMotion(cfg, refs, self._ws, self._length)
        self._lost = LostFootholdReflex(cfg, robot.neighbours)
        self._catch = CatchReflex(cfg)
        self._deadlock = DeadlockMonitor(cfg)
        self._odometry = Odometry()
        self._legs = Legs(refs.copy())
        self._plan: CommandPlan | None = None
        self._time: float | None = None
        self._steps = 0
        self.reset(None)

    # ---- public API ---------------------------------------------------------------------
    def reset(self, sensors: Sensors | None) -> None:
        """Start from the sensed stance (all feet supporting)."""
        feet = self._refs.copy() if sensors is None else np.array(sensors.feet_in_body, dtype=float)
        self._legs = Legs(feet)
        self._plan = None
        self._time = None
        self._steps = 0
        for role in (
            self._footholds, self._step_rule, self._body, self._lost, self._catch,
            self._deadlock, self._odometry,
        ):
            role.reset()

    @property
    def stats(self) -> ControllerStats:
        return ControllerStats(
            steps=self._steps,
            retries=self._footholds.retries + self._lost.resteps,
            escapes=self._deadlock.escapes,
            escaping=self._deadlock.escaping,
            stroke=self._plan.stroke if self._plan is not None else 0.0,
            phases=self._legs.phases(),
            catches=self._catch.catches,
        )

    @property
    def references_in_body(self) -> Array:
        return self._refs

    def stroke_for(self, command: DrivingCommand) -> float:
        """Stroke [m] of progress for a command: the workspace-fitted gamma, scaled."""
        return stroke_for(command, self._refs, self._ws, self._length, self.config.stroke_fraction)

    def step(self, obs: Observation) -> Action:
        """One control tick: sense, decide lifts, move the body, advance swings, act."""
        t = obs.time
        dt = 0.0 if self._time is None else max(t - self._time, 0.0)
        self._time = t
        plan = self._sense_command(obs.command)
        legs = self._legs
        sensors = obs.sensors
        gravity = gravity_in_body(sensors.roll, sensors.pitch)
        touched = self._touchdowns(obs)
        self._lost.update(t, legs, obs.contact, self._lift)
        com = self._com()
        attitude = np.array([sensors.roll, sensors.pitch])
        self._catch.update(t, dt, attitude, self._body.commanded_tilt, legs, com, gravity)
        self._decide_lifts(t, plan, gravity, com)
        body = self._body.step(
            dt, legs, plan, self._odometry, gravity=gravity, com=com,
            escaping=self._deadlock.escaping, unloading=self._step_rule.unloading,
        )
        self._deadlock.update(
            t, dt, moving=plan.moving, stepping=bool(legs.swings),
            progressing=body.progressing, blocked=body.blocked, touched=touched,
        )
        self._move_body(body.transform)
        self._advance_swings(dt, body.transform)
        joints, reachable = self.robot.ik(legs.feet)
        return Action(
            feet_in_body=legs.feet.copy(),
            joints=joints,
            reachable=reachable,
            stance=legs.stance.copy(),
        )

    # ---- the tick's parts -----------------------------------------------------------------
    def _sense_command(self, command: DrivingCommand) -> CommandPlan:
        """Plan a new command: gamma and the AEPs; legs already swinging aim anew."""
        if self._plan is not None and command == self._plan.command:
            return self._plan
        self._odometry.start_path()
        cfg = self.config
        plan = CommandPlan.build(
            command, self._refs, self._ws, self._length, cfg.speed, cfg.stroke_fraction
        )
        self._plan = plan
        for leg, swing in self._legs.swings.items():
            self._footholds.retarget(leg, swing, plan.aep[leg])
        return plan

    def _touchdowns(self, obs: Observation) -> bool:
        """Swinging feet past their lift that sense contact become supports."""
        legs = self._legs
        touched = False
        for leg in list(legs.swings):
            if legs.swings[leg].phase is SwingPhase.LIFT or not obs.contact[leg]:
                continue
            legs.feet[leg] = obs.feet_in_body[leg]
            legs.stance[leg] = True
            del legs.swings[leg]
            self._steps += 1
            touched = True
        return touched

    def _com(self) -> Array:
        q, _ = self.robot.ik(self._legs.feet)
        return self.robot.com_in_body(q)

    def _decide_lifts(self, t: float, plan: CommandPlan, gravity: Array, com: Array) -> None:
        legs = self._legs
        lags, distance = lags_and_distances(legs, self._refs, plan)
        worth = distance >= step_threshold(self.config, plan, self._ws)
        rule = self._step_rule
        if isinstance(rule, PeriodicStepRule):
            lifted = rule.decide(
                t, legs, lags, worth, required_margin=self.config.min_margin,
                margin_of=lambda s: static_margin(com, legs.feet[s & legs.bearing], gravity),
            )
        else:

            def margin_of(support: NDArray[np.bool_]) -> float:
                return static_margin(com, legs.feet[support & legs.bearing], gravity)

            lifted = rule.decide(t, legs, lags, worth, plan.stroke, margin_of)
        for leg in lifted:
            self._lift(leg)

    def _lift(self, leg: int) -> None:
        """Start a swing of ``leg`` toward its intended AEP."""
        legs = self._legs
        assert self._plan is not None
        legs.swings[leg] = self._footholds.start_swing(leg, legs.feet[leg], self._plan.aep[leg])
        legs.stance[leg] = False
        self._step_rule.forget(leg)

    def _move_body(self, transform: Array) -> None:
        legs = self._legs
        legs.feet[legs.stance] = transform_points(transform, legs.feet[legs.stance])
        self._odometry.move(transform)

    def _advance_swings(self, dt: float, transform: Array) -> None:
        legs = self._legs
        for leg, swing in list(legs.swings.items()):
            swing.move_with_body(transform)
            if advance(swing, leg, dt, self._limits):
                self._footholds.refuse(leg, swing)
            legs.feet[leg] = swing.foot
