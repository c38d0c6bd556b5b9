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

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from freegait.command import DrivingCommand
from freegait.controller.body import BodyMotion
from freegait.controller.caution import Caution
from freegait.controller.config import ControllerConfig
from freegait.controller.crawl import (
    KEEP_EXTRA_M,
    TAKE_EXTRA_M,
    Crawl,
    SwayRoom,
    feet_step_toward,
)
from freegait.controller.crawl_plan import CrawlPlanner
from freegait.controller.deadlock import DeadlockMonitor, Recovery
from freegait.controller.footholds import FootholdSearch
from freegait.controller.legs import Legs
from freegait.controller.odometry import Odometry
from freegait.controller.perception import FootholdClassifier
from freegait.controller.periodic import PeriodicGait
from freegait.controller.periodic_rule import PeriodicStepRule
from freegait.controller.plan import CommandPlan, stroke_for
from freegait.controller.reflexes import MIN_SUPPORT, CatchReflex, LostFootholdReflex
from freegait.controller.righting import REACH_BELOW_M, Righting, tilt_of
from freegait.controller.rolling import SoleRolling
from freegait.controller.sensing import ContactFilter
from freegait.controller.step_rule import FreeStepRule, lags_and_distances, step_threshold
from freegait.controller.swing import (
    Swing,
    SwingLimits,
    SwingPhase,
    above_ground,
    advance,
    climb_z,
)
from freegait.geometry import fit_planar_rigid, rot_x, rot_y, rot_z, transform_points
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
#: A probe that ends this far [m] above every foot that senses the ground is in the air.
AIR_CLEARANCE_M = 0.01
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
        aborts: swings aborted back to their lift-off points (budget spent, no candidate
            left, a lost neighbour's turn, or a deadlock).
        resteps: supporting legs re-stepped because their foothold was lost.
        deadlocks: deadlocks by progress detected.
        longest_swing: the longest time [s] a swing now in progress has been in the air.
    """

    steps: int
    retries: int
    escapes: int
    escaping: bool
    stroke: float
    phases: tuple[str, ...]
    catches: int = 0
    aborts: int = 0
    resteps: int = 0
    deadlocks: int = 0
    longest_swing: float = 0.0


@dataclass(frozen=True)
class ControllerEvent:
    """Something that happened to a leg: for logs and for a person debugging a run.

    Attributes:
        time: when [s].
        leg: leg index (-1: the whole robot).
        kind: ``"lift"``, ``"touchdown"``, ``"return"`` (an aborted swing landed back),
            ``"refusal"``, ``"catch"``, ``"abort"``, ``"restep"``, ``"deadlock"``, ``"escape"``,
            ``"righting"`` (the body is levelled before walking on; controller/righting.py),
            ``"reach"`` (a probe ended in the air, above the ground the other feet stand on:
            the foot waits there instead of being refused).
    """

    time: float
    leg: int
    kind: str


#: The crawl plans (controller/crawl_plan.py) only for commands whose rotation moves the
#: feet by at most this share of the translation (straight lines and crab).
PLAN_TURN_SHARE = 0.05
#: A crawling leg that holds the turn this long [s] without lifting gives it up until a
#: foot next moves.
CRAWL_PATIENCE_S = 1.0

#: Legs of a robot that crawls (controller/crawl.py).
CRAWL_LEGS = 4


def _without(mask: NDArray[np.bool_], leg: int) -> NDArray[np.bool_]:
    """A copy of ``mask`` with ``leg`` cleared."""
    out = mask.copy()
    out[leg] = False
    return out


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
        vertical = cfg.step_height / (LIFT_SHARE * cfg.swing_time)
        self._limits = SwingLimits(
            swing_time=cfg.swing_time,
            vertical_speed=vertical,
            horizontal_speed=nominal / (TRANSFER_SHARE * cfg.swing_time),
            bottom_z=self._ws.centre[:, 2] - self._ws.z_below + BOTTOM_MARGIN_M,
            top_z=self._ws.centre[:, 2] + self._ws.z_above - TOP_MARGIN_M,
            reference_z=refs[:, 2],
            probe_depth=cfg.probe_depth,
            climb_speed=cfg.climb_speed_factor * vertical,
            landing_band=cfg.landing_band,
            landing_speed=cfg.landing_speed_factor * vertical,
        )
        self._odometry = Odometry()
        self._footholds = FootholdSearch(cfg, refs, self._ws, self._limits.top_z, self._odometry)
        self._step_rule: FreeStepRule | PeriodicStepRule = (
            FreeStepRule(cfg, robot.neighbours)
            if cfg.gait == "free"
            else PeriodicStepRule(
                # A periodic schedule times its lifts by the swings' real duration.
                PeriodicGait.build(cfg.gait, robot.n_legs, cfg.duty_factor),
                self._limits.duration,
            )
        )
        self._lost = LostFootholdReflex(cfg, robot.neighbours, self._limits.bottom_z)
        self._catch = CatchReflex(cfg)
        self._deadlock = DeadlockMonitor(cfg, self._length)
        self._caution = Caution(cfg.caution_time, cfg.caution_floor, cfg.caution_start)
        self._righting = Righting(cfg.righting_tilt, 0.5 * cfg.righting_tilt, cfg.righting_delay,
                                  cfg.righting_limit)
        self._contacts = ContactFilter(robot.n_legs, cfg.contact_off_time)
        self._rolling = SoleRolling(robot, cfg.foot_radius or 0.0)
        self._legs = Legs(refs.copy())
        # Four legs on the free gait crawl: every lift needs a sway, and the footholds
        # decide whether one can be had (controller/crawl.py).
        self._crawl = (
            Crawl(self._ws.centre[:, :2].tolist(), self._ws.radius.tolist(),
                  robot.neighbours.tolist(), cfg.stability_margin)
            if robot.n_legs == CRAWL_LEGS and cfg.gait == "free" else None
        )
        self._rooms: list[SwayRoom] | None = None
        self._planner = (
            CrawlPlanner(self._ws.centre[:, :2].tolist(), self._ws.radius.tolist(),
                         cfg.stability_margin + TAKE_EXTRA_M, depth=cfg.crawl_plan_steps)
            if self._crawl is not None and cfg.crawl_plan_steps > 0 else None
        )
        #: (key, leg) of the crawl's last plan: a plan holds until a foot moves or a leg
        #: loses its patience (the key: the event count and how many legs have).
        self._planned: tuple[tuple[int, int], int | None] | None = None
        #: Legs that lost their patience since event ``_tired_key`` (:meth:`_patience`),
        #: and since when [s] the crawl has waited for a lift.
        self._tired: set[int] = set()
        self._tired_key = -1
        self._waiting_since = 0.0
        #: With the planner: the body shift [m] at which each leg may lift (crawl_plan.py).
        self._lift_shifts: list[tuple[float, float] | None] | None = None
        self._event_count = 0
        #: Where each crawling leg stood before its last step [m], odometry frame.
        self._left_at: dict[int, tuple[float, float]] = {}
        self._body = BodyMotion(
            cfg, refs, self._ws, self._length, crawling=self._crawl is not None
        )
        self._new_command = False
        #: Events since the last :meth:`drain_events`.
        self.events: list[ControllerEvent] = []
        self._plan: CommandPlan | None = None
        self._time: float | None = None
        self._steps = 0
        self._gravity = _DOWN.copy()
        self.reset(None)

    # ---- public API ---------------------------------------------------------------------
    def reset(self, sensors: Sensors | None) -> None:
        """Start from the sensed stance (all feet supporting)."""
        feet = self._refs.copy() if sensors is None else np.array(sensors.feet_in_body, dtype=float)
        self._legs = Legs(feet)
        self._plan = None
        self._time = None
        self._steps = 0
        self._new_command = False
        self.events = []
        for role in (
            self._footholds, self._step_rule, self._body, self._lost, self._catch,
            self._deadlock, self._odometry, self._contacts, self._rolling, self._caution,
            self._righting,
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
            aborts=self._footholds.aborts,
            resteps=self._lost.resteps,
            deadlocks=self._deadlock.deadlocks,
            longest_swing=max((w.age for w in self._legs.swings.values()), default=0.0),
        )

    def drain_events(self) -> list[ControllerEvent]:
        """The events since the last call, oldest first."""
        events, self.events = self.events, []
        return events

    @property
    def references_in_body(self) -> Array:
        return self._refs

    @property
    def swing_duration(self) -> float:
        """Nominal duration [s] of a swing onto ground where it was expected: the swing time
        and what the soft touch-down adds."""
        return self._limits.duration

    def use_foothold_classifier(self, classifier: FootholdClassifier | None) -> None:
        """Lend the controller perception: ``classifier`` judges body-frame candidate
        footholds (controller/perception.py); ``None`` makes it blind again (the default)."""
        self._footholds.classifier = classifier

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
        self._gravity = gravity
        contact = self._contacts.update(t, obs.contact)
        touched = self._touchdowns(obs, contact)
        com = self._com()
        was_righting = self._righting.active
        righting = self._righting.update(
            dt, tilt_of(gravity), bool((legs.stance & ~contact).any())
        )
        if righting and not was_righting:
            self._event(-1, "righting")
        # While righting, feet that hang may reach below their workspace floors.
        reach_below = REACH_BELOW_M if righting else 0.0
        self._lost.update(
            t, dt, legs, contact, self._restep, self._abort,
            lambda leg: self._sensed_margin(_without(legs.stance, leg), com, gravity)
            >= self.config.min_margin,
            gravity=gravity,
            reach_below=reach_below,
        )
        attitude = np.array([sensors.roll, sensors.pitch])
        tilt = self._body.commanded_tilt
        for leg in self._catch.update(t, dt, attitude, tilt, legs, com, gravity):
            self._footholds.catch_target(leg, legs.swings[leg])
            self._event(leg, "catch")
        if not righting:
            self._decide_lifts(t, plan, gravity, com)
        # Caution slows only the body; the deadlock judge still expects the command's rate.
        share = 0.0 if righting else self._caution.update(dt, self._footholds.retries)
        body_plan = replace(plan, rate=plan.rate * share) if share < 1.0 and plan.moving else plan
        body = self._body.step(
            dt, legs, body_plan, self._odometry, gravity=gravity, com=com,
            escaping=self._deadlock.escaping, unloading=self._unloading(),
            sway=None if righting else self._crawl_sway(dt), level=righting,
        )
        escapes = self._deadlock.escapes
        self._deadlock.update(
            t, dt, moving=plan.moving, stepping=bool(legs.swings),
            progressing=body.progressing, blocked=body.blocked, touched=touched,
        )
        self._move_body(body.transform, sensors.yaw_rate, dt, reach_below)
        self._recover(t, plan)
        if self._deadlock.escapes != escapes:
            self._event(-1, "escape")
        self._advance_swings(dt, body.transform, obs.feet_in_body)
        joints, reachable = self.robot.ik(legs.feet)
        self._rolling.record(joints, legs.stance & contact, -gravity)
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
        self._new_command = True
        for leg, swing in self._legs.swings.items():
            self._footholds.retarget(leg, swing, plan.aep[leg])
        return plan

    def _touchdowns(self, obs: Observation, contact: NDArray[np.bool_]) -> bool:
        """Swinging feet past their lift that sense contact become supports, their targets
        where they stand in the commanded body frame (:meth:`_landing_target`)."""
        legs = self._legs
        touched = False
        lag: tuple[float, Array] | None = None
        for leg in list(legs.swings):
            swing = legs.swings[leg]
            if swing.phase is SwingPhase.LIFT or not obs.contact[leg]:
                continue
            if lag is None:
                lag = self._servo_lag(obs, contact)
            legs.feet[leg] = _landing_target(obs.feet_in_body[leg], lag)
            legs.stance[leg] = True
            del legs.swings[leg]
            if swing.aborting:
                if isinstance(self._step_rule, FreeStepRule):
                    self._step_rule.rest(leg, obs.time)
                self._event(leg, "return")
            else:
                self._steps += 1
                touched = True
                self._event(leg, "touchdown")
        return touched

    def _servo_lag(self, obs: Observation, contact: NDArray[np.bool_]) -> tuple[float, Array]:
        """The planar rigid offset (angle [rad], translation (2,) [m]) from the supporting
        feet's targets to where their encoders put them: the servos' lag behind the
        commanded body motion (none with fewer than three sensed supports, or with
        ``landing_lag`` off)."""
        legs = self._legs
        support = legs.stance & contact
        if not self.config.landing_lag or int(support.sum()) < MIN_SUPPORT:
            return 0.0, np.zeros(2)
        return fit_planar_rigid(legs.feet[support, :2], obs.feet_in_body[support, :2])

    def _event(self, leg: int, kind: str) -> None:
        self.events.append(ControllerEvent(self._time or 0.0, leg, kind))
        self._event_count += 1

    def _com(self) -> Array:
        q, _ = self.robot.ik(self._legs.feet)
        return self.robot.com_in_body(q)

    def _decide_lifts(self, t: float, plan: CommandPlan, gravity: Array, com: Array) -> None:
        legs = self._legs
        lags, distance = lags_and_distances(legs, self._refs, plan)
        threshold = step_threshold(self.config, plan, self._ws)
        worth = distance >= threshold
        # A step is worth it only if the best foothold the leg can get is far enough: where
        # the AEP lies in a felt hole, the leg would land on the same spot again.
        for i in np.flatnonzero(worth & legs.stance).tolist():
            best = self._footholds.best_foothold(i, plan.aep[i])
            if best is not None and np.hypot(*(best[:2] - legs.feet[i, :2])) < threshold:
                worth[i] = False
        rule = self._step_rule
        self._rooms = self._lift_shifts = None
        if self._crawl is not None and legs.stance.all() and not legs.swings:
            assert isinstance(rule, FreeStepRule)
            u = self._crawl_direction(plan)
            liftable = self._crawl_liftable(u, com, rule.unloading)
            if self._planner is not None:
                liftable = self._patience(t, rule.unloading, liftable)
            lifted = rule.decide_crawl(
                t, legs, lags, worth,
                lambda support: self._sensed_margin(support, com, gravity),
                liftable,
                preferred=self._planned_leg(plan, u, com) if worth.any() else None,
            )
        elif isinstance(rule, PeriodicStepRule):
            lifted = rule.decide(
                t, legs, lags, worth, required_margin=self.config.min_margin,
                margin_of=lambda s: static_margin(com, legs.feet[s & legs.bearing], gravity),
            )
        else:
            lifted = rule.decide(
                t, legs, lags, worth, plan.stroke,
                lambda support: self._sensed_margin(support, com, gravity),
            )
        for leg in lifted:
            if legs.sensed[leg]:
                # It stood and bore here: a foothold for the legs that follow.
                self._footholds.remember_foothold(legs.feet[leg])
            self._lift(leg)

    def _sensed_margin(self, support: NDArray[np.bool_], com: Array, gravity: Array) -> float:
        """Static margin [m] of ``support`` judged on its feet that sense contact: a support
        whose sensor is off may not bear, so a lift or a re-step must leave three feet
        known to bear around the centre of mass."""
        legs = self._legs
        return static_margin(com, legs.feet[support & legs.sensed], gravity)

    def _unloading(self) -> int | None:
        """The leg the body sways off: a lost foothold waiting to be re-stepped outranks
        the step rule's blocked turn."""
        if self._lost.waiting is not None and not self._legs.swings:
            return self._lost.waiting
        return self._step_rule.unloading

    def _lift(self, leg: int) -> None:
        """Start a swing of ``leg`` toward its intended AEP."""
        legs = self._legs
        assert self._plan is not None
        legs.swings[leg] = self._footholds.start_swing(leg, legs.feet[leg], self._plan.aep[leg])
        if self._planner is not None:
            x, y = self._odometry.body_to_odometry_xy(legs.feet[leg : leg + 1, :2])[0]
            self._left_at[leg] = (float(x), float(y))
        if self._crawl is not None:
            self._crawl_footholds(leg, legs.swings[leg])
        legs.stance[leg] = False
        self._step_rule.forget(leg)
        self._event(leg, "lift")

    def _crawl_liftable(
        self, u: tuple[float, float] | None, com: Array, holder: int | None
    ) -> list[bool]:
        """The legs a sway can give their lift's margin (the turn's holder needs less), and
        this tick's rooms or, with the plan's direction ``u``, lift shifts, which the sway
        aims at."""
        assert self._crawl is not None
        feet_xy = self._legs.feet[:, :2].tolist()
        com_xy = (float(com[0]), float(com[1]))
        if u is None:
            self._rooms = self._crawl.rooms(feet_xy, com_xy)
            return self._crawl.liftable(self._rooms, holder)
        assert self._planner is not None
        margin = self.config.stability_margin
        self._lift_shifts = [
            self._planner.lift_target(
                feet_xy, com_xy, k, u, margin + (KEEP_EXTRA_M if k == holder else TAKE_EXTRA_M)
            )
            for k in range(len(feet_xy))
        ]
        return [s is not None for s in self._lift_shifts]

    def _crawl_direction(self, plan: CommandPlan) -> tuple[float, float] | None:
        """The unit direction the command moves the body in (body frame), or ``None`` (a
        turning command, or no planner: the plan is planar and translates the body)."""
        if self._planner is None:
            return None
        vx, vy, omega = plan.twist_floats
        size = math.hypot(vx, vy)
        if size < 1e-6 or abs(omega) * self._length > PLAN_TURN_SHARE * size:
            return None
        return (vx / size, vy / size)

    def _patience(self, t: float, holder: int | None, liftable: list[bool]) -> list[bool]:
        """When the holder's room to lift has closed under the sway, or the crawl has not
        lifted a leg for :data:`CRAWL_PATIENCE_S` while one held the turn (the planar plan
        promised a margin the sensed one does not give: the legs' mass follows the feet),
        the holder has no room until a foot next moves, and the turn and the plan go to
        another leg."""
        if self._tired_key != self._event_count:
            self._tired_key, self._tired, self._waiting_since = self._event_count, set(), t
        if holder is not None and (
            not liftable[holder] or t - self._waiting_since >= CRAWL_PATIENCE_S
        ):
            self._tired.add(holder)
            self._waiting_since = t
        return [ok and k not in self._tired for k, ok in enumerate(liftable)]

    def _planned_leg(
        self, plan: CommandPlan, u: tuple[float, float] | None, com: Array
    ) -> int | None:
        """The leg the crawl's plan toward ``u`` steps next (planned again once a foot has
        moved, or once a leg has lost its patience)."""
        if u is None:
            return None
        key = (self._event_count, len(self._tired))
        if self._planned is None or self._planned[0] != key:
            assert self._planner is not None
            fresh = [k for k in range(self.robot.n_legs) if k not in self._tired]
            step = self._planner.plan(self._legs.feet[:, :2].tolist(),
                                      (float(com[0]), float(com[1])), u, legs=fresh,
                                      least_move=step_threshold(self.config, plan, self._ws),
                                      left=self._left_in_body())
            self._planned = (key, None if step is None else step.first.leg)
        return self._planned[1]

    def _left_in_body(self) -> dict[int, tuple[float, float]]:
        """Where each leg stood before its last step [m], body frame."""
        if not self._left_at:
            return {}
        legs = list(self._left_at)
        xy = self._odometry.odometry_to_body_xy(np.array([self._left_at[k] for k in legs]))
        return {k: (float(x), float(y)) for k, (x, y) in zip(legs, xy, strict=True)}

    def _crawl_sway(self, dt: float) -> Array | None:
        """The feet shift [m] of this tick's crawl sway, or ``None`` when not crawling over
        a leg that waits to lift."""
        leg = self._step_rule.unloading
        if self._crawl is None or leg is None or self._legs.swings:
            return None
        if self._lift_shifts is not None:
            dx, dy = feet_step_toward(self._lift_shifts[leg], self.config.speed * dt)
        elif self._rooms is not None:
            dx, dy = self._crawl.sway(self._rooms[leg], self.config.speed * dt)
        else:
            return None
        return np.array([dx, dy, 0.0])

    def _crawl_footholds(self, leg: int, swing: Swing) -> None:
        """Order a crawling swing's candidates by the room they leave the next lift, and
        hold them on the ground (planned against the other feet where they stand, they must
        not move forward with the body)."""
        legs, plan = self._legs, self._plan
        assert self._crawl is not None and plan is not None
        swing.ground_fixed = True
        if not len(swing.candidates):
            return
        com = self._com()
        com_xy = (float(com[0]), float(com[1]))
        least_move = step_threshold(self.config, plan, self._ws)
        u = self._crawl_direction(plan)
        if u is not None:
            assert self._planner is not None
            step = self._planner.plan(legs.feet[:, :2].tolist(), com_xy, u, legs=[leg],
                                      body_now=True, least_move=least_move,
                                      left=self._left_in_body())
            if step is not None:
                x, y = step.first.landing
                gap = np.hypot(swing.candidates[:, 0] - x, swing.candidates[:, 1] - y)
                swing.candidates = swing.candidates[np.argsort(gap, kind="stable")]
                return
        rule = self._step_rule
        assert isinstance(rule, FreeStepRule)
        lags, _ = lags_and_distances(legs, self._refs, plan)
        stuck = rule.stuck
        helping = stuck is not None and stuck != leg
        if stuck is not None and helping:
            next_leg = stuck
        else:
            next_leg = max((k for k in range(len(lags)) if k != leg), key=lambda k: lags[k])
        order = self._crawl.foothold_order(
            leg, swing.candidates[:, :2].tolist(), legs.feet[:, :2].tolist(),
            com_xy, next_leg, helping, least_move,
        )
        swing.candidates = swing.candidates[order]

    def _restep(self, leg: int) -> None:
        """A supporting leg lost its foothold: it steps again, and the spot it lost is a
        felt hole (not a foothold to come back to)."""
        self._lift(leg)
        swing = self._legs.swings[leg]
        self._footholds.forget_foothold(leg, swing, self._clear_z(leg, swing))
        self._event(leg, "restep")

    def _abort(self, leg: int) -> None:
        if self._footholds.abort(leg, self._legs.swings[leg]):
            self._event(leg, "abort")

    def _clear_z(self, leg: int, swing: Swing) -> float:
        """Body-frame height [m] a foot climbing out of a hole must reach (:func:`climb_z`),
        over the footholds of its supporting ring neighbours (else of the bearing feet)."""
        legs = self._legs
        near = [int(k) for k in self.robot.neighbours[leg] if legs.stance[k]]
        if not near:
            near = [int(k) for k in np.flatnonzero(legs.bearing)]
        points = np.stack([swing.foot[:2], swing.target[:2]])
        return climb_z(points, legs.feet[near], -self._gravity, self.config.step_height)

    def _at_floor(self, leg: int, swing: Swing, sensed_foot: Array) -> None:
        """A swing stood a whole tick at its floor without contact: the ground refused it,
        unless the foot is in the air (out of reach, not over a hole), where it waits."""
        if self._in_air(sensed_foot):
            if not swing.reaching:
                swing.reaching = True
                self._event(leg, "reach")
            return
        self._footholds.refuse(leg, swing, sensed_foot, self._clear_z(leg, swing))
        self._event(leg, "refusal")

    def _in_air(self, foot: Array) -> bool:
        """A probe that reached its floor at ``foot`` (sensed, body frame [m]) is in the air:
        above every supporting foot that senses the ground, along gravity, by
        :data:`AIR_CLEARANCE_M` (the body is tipped away from it; docs/controller.md)."""
        legs = self._legs
        felt = legs.feet[legs.stance & legs.sensed]
        return above_ground(foot, felt, -self._gravity, AIR_CLEARANCE_M)

    def _recover(self, t: float, plan: CommandPlan) -> None:
        """Swings over budget are aborted; a deadlock by progress gets its recovery."""
        legs = self._legs
        for leg, swing in list(legs.swings.items()):
            if not swing.aborting and self._footholds.over_budget(swing):
                self._abort(leg)
        recovery = self._deadlock.judge_progress(
            t, moving=plan.moving, new_command=self._new_command, steps=self._steps,
            odometry=self._odometry, rate=plan.rate,
        )
        self._new_command = False
        if recovery is None:
            return
        self._event(-1, "deadlock")
        failing = [leg for leg, w in legs.swings.items() if w.age >= self.config.swing_time]
        if recovery is Recovery.ABORT_SWINGS and failing:
            for leg in failing:
                self._abort(leg)
            return
        lost = [leg for leg in self._lost.lost(t) if legs.stance[leg]]
        if recovery is not Recovery.ESCAPE and lost and legs.stance.sum() > MIN_SUPPORT:
            self._restep(lost[0])
            return
        if not self._deadlock.escaping:
            self._deadlock.escape(t)

    def _move_body(
        self, transform: Array, yaw_rate: float | None, dt: float, reach_below: float = 0.0
    ) -> None:
        legs = self._legs
        legs.feet[legs.stance] = transform_points(transform, legs.feet[legs.stance])
        rolled = self._rolling.shift()
        if rolled is not None:
            legs.feet[legs.stance] += rolled[legs.stance]
        # Supporting feet that do not bear were free of the workspace's floor and ceiling in
        # the body step (BodyMotion): they are held inside them here (down to ``reach_below``
        # [m] under the floor), sliding along z.
        loose = legs.stance & ~legs.bearing
        if loose.any():
            z = legs.feet[loose, 2]
            legs.feet[loose, 2] = np.clip(
                z, self._limits.bottom_z[loose] - reach_below, self._limits.top_z[loose]
            )
        measured = yaw_rate * dt if self.config.use_gyro and yaw_rate is not None else None
        self._odometry.move(transform, measured)

    def _advance_swings(self, dt: float, transform: Array, sensed_feet: Array) -> None:
        legs = self._legs
        for leg, swing in list(legs.swings.items()):
            swing.move_with_body(transform)
            self._footholds.look_again(swing)
            if advance(swing, leg, dt, self._limits):
                self._at_floor(leg, swing, sensed_feet[leg])
            legs.feet[leg] = swing.foot


#: A landing foot's target is moved by at most this [m] for the servos' lag; a larger fit
#: means supporting feet that slid, not lag.
MAX_LAG_M = 0.015


def _landing_target(sensed: Array, lag: tuple[float, Array]) -> Array:
    """Target [m] (body frame) of a foot that lands where its encoders put it, ``sensed``:
    moved into the commanded body frame by the supporting feet's ``lag``.

    In stance every servo lags its moving target by about the same rigid offset (in MuJoCo
    at 0.1 m/s, 2.7 mm). A landing foot held where it is sensed carries no lag, so the body
    falls back by that offset while its servos take it up, at every touch-down, and walks
    short of what the odometry believes (docs/controller.md, "A landing foot joins the
    lag (an option)").
    """
    angle, shift = lag
    if angle == 0.0 and not shift.any():
        return sensed.copy()
    target = sensed.copy()
    target[:2] = rot_z(angle)[:2, :2].T @ (sensed[:2] - shift)
    if math.hypot(*(target[:2] - sensed[:2])) > MAX_LAG_M:
        return sensed.copy()
    return target
