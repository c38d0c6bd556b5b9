"""The free-gait controller: the paper's three sub-problems tied together, one tick at a time.

Each tick: feet that sensed contact while lowering become supports; legs allowed by the
step rule lift; the body moves by balance control (the supporting feet all move by one rigid
transform in the body frame, limited so no foot leaves its workspace and the robot stays
stable); swinging feet advance. Design choices the paper leaves open are in
docs/controller.md.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from freegait.command import DrivingCommand
from freegait.controller.aep import intended_aep, lag, max_stroke
from freegait.controller.balance import (
    free_curvature,
    free_gradient,
    progress_curvature,
    progress_gradient,
    rate_limited_step,
)
from freegait.controller.config import ControllerConfig
from freegait.controller.gait import choose_lifts, neighbour_winners
from freegait.controller.periodic import PeriodicGait
from freegait.controller.swing import Swing, SwingLimits, SwingPhase, advance, search_pattern
from freegait.geometry import planar_exp, rot_x, rot_y, rot_z, transform_points
from freegait.interface import Action, Observation, Sensors
from freegait.robot.model import RobotModel
from freegait.stability import static_margin

Array = NDArray[np.float64]

_INSIDE = 1e-3  # [m] footholds are chosen this far inside the workspace wall


@dataclass(frozen=True)
class ControllerStats:
    """Counters and state for logs and metrics.

    Attributes:
        steps: completed swings.
        retries: footholds refused by the ground.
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


class FreeGaitController:
    """Porta and Celaya's free-gait controller for an n-legged robot.

    The controller reads only an :class:`Observation` (sensed feet, contacts, attitude, the
    driving command) and returns an :class:`Action` (foot and joint targets).
    """

    def __init__(self, robot: RobotModel, config: ControllerConfig | None = None) -> None:
        self.robot = robot
        self.config = config or ControllerConfig()
        cfg = self.config
        refs = robot.references_in_body.copy()
        if cfg.body_height is not None:
            refs[:, 2] = -cfg.body_height
        self._refs = refs
        self._ws = robot.workspaces
        self._length = robot.characteristic_length
        self._neighbours = robot.neighbours
        straight = DrivingCommand().twist(self._length)
        nominal = cfg.stroke_fraction * max_stroke(refs[:, :2], self._ws.radius - _INSIDE, straight)
        self._limits = SwingLimits(
            swing_time=cfg.swing_time,
            vertical_speed=cfg.step_height / (0.25 * cfg.swing_time),
            horizontal_speed=nominal / (0.8 * cfg.swing_time),
            bottom_z=self._ws.centre[:, 2] - self._ws.z_below + 1e-4,
            top_z=self._ws.centre[:, 2] + self._ws.z_above - 1e-3,
        )
        self._pattern = search_pattern(cfg.search_radius, cfg.search_rings)
        self._spacing = cfg.search_radius / cfg.search_rings
        self._periodic = (
            None
            if cfg.gait == "free"
            else PeriodicGait.build(cfg.gait, robot.n_legs, cfg.duty_factor)
        )
        self._command: DrivingCommand | None = None
        self.reset(None)

    # ---- public API ---------------------------------------------------------------------
    def reset(self, sensors: Sensors | None) -> None:
        """Start from the sensed stance (all feet supporting)."""
        n = self.robot.n_legs
        self._feet = (
            self._refs.copy() if sensors is None else np.array(sensors.feet_in_body, dtype=float)
        )
        self._stance = np.ones(n, dtype=bool)
        self._swings: dict[int, Swing] = {}
        self._eligible_since: list[float | None] = [None] * n
        self._time: float | None = None
        self._lost_since: list[float | None] = [None] * n
        self._bearing = np.ones(n, dtype=bool)
        self._sensed = np.ones(n, dtype=bool)
        self._tipping_since: float | None = None
        self._attitude: Array | None = None
        self._commanded_tilt = np.zeros(2)
        self._catches = 0
        self._next_lift: Array | None = None
        self._steps = 0
        self._retries = 0
        self._escapes = 0
        self._escape_until: float | None = None
        self._stuck_time = 0.0
        self._unload: int | None = None
        self._odom = np.eye(3)  # planar body pose in the odometry frame (SE(2))
        self._path_start = np.eye(3)
        self._command = None

    @property
    def stats(self) -> ControllerStats:
        phases = tuple(
            self._swings[i].phase.value if i in self._swings else "support"
            for i in range(self.robot.n_legs)
        )
        return ControllerStats(
            steps=self._steps,
            retries=self._retries,
            escapes=self._escapes,
            escaping=self._escape_until is not None,
            stroke=self._stroke if self._command is not None else 0.0,
            phases=phases,
            catches=self._catches,
        )

    @property
    def references_in_body(self) -> Array:
        return self._refs

    def stroke_for(self, command: DrivingCommand) -> float:
        """Stroke [m] of progress for a command: the workspace-fitted gamma, scaled."""
        twist = command.twist(self._length)
        return self.config.stroke_fraction * max_stroke(
            self._refs[:, :2], self._ws.radius - _INSIDE, twist
        )

    def step(self, obs: Observation) -> Action:
        """One control tick."""
        cfg = self.config
        t = obs.time
        dt = 0.0 if self._time is None else max(t - self._time, 0.0)
        self._time = t
        if obs.command != self._command:
            self._set_command(obs.command)
        gravity = self._gravity(obs.sensors.roll, obs.sensors.pitch)

        touched = self._touchdowns(obs)
        self._bearing = self._bearing_feet(t, obs.contact)
        com = self._com(self._feet)
        self._catch_if_tipping(t, dt, obs.sensors.roll, obs.sensors.pitch, gravity, com)
        self._lift_legs(t, gravity, com)
        transform, progressing, blocked = self._balance(dt, gravity, com)

        moving = self._rate > 0.0
        stepping = bool(self._swings)
        if moving and not stepping and not progressing:
            self._stuck_time += dt
        else:
            self._stuck_time = 0.0
        if self._escape_until is not None and (touched or t >= self._escape_until):
            self._escape_until = None
        if (
            self._escape_until is None
            and blocked
            and self._stuck_time >= cfg.deadlock_time
            and cfg.balance == "trajectory"
        ):
            self._escape_until = t + cfg.escape_time
            self._escapes += 1
            self._stuck_time = 0.0

        stance = self._stance
        self._feet[stance] = transform_points(transform, self._feet[stance])
        self._odom = self._odom @ _planar_inverse(transform)
        for leg, swing in list(self._swings.items()):
            swing.move_with_body(transform)
            if advance(swing, leg, dt, self._limits):
                self._refuse(leg, swing)
            self._feet[leg] = swing.foot
        joints, reachable = self.robot.ik(self._feet)
        return Action(
            feet_in_body=self._feet.copy(),
            joints=joints,
            reachable=reachable,
            stance=stance.copy(),
        )

    # ---- commands -------------------------------------------------------------------------
    def _set_command(self, command: DrivingCommand) -> None:
        """Recompute gamma and the AEPs; retarget legs already swinging."""
        self._command = command
        self._path_start = self._odom.copy()
        self._twist = command.twist(self._length)
        self._rate = command.progress_rate_limit(self._length, self.config.speed)
        if command.is_stop:
            self._stroke = 0.0
            self._aep = self._refs.copy()
        else:
            self._stroke = self.stroke_for(command)
            self._aep = intended_aep(self._refs, self._twist, self._stroke)
        for leg, swing in self._swings.items():
            swing.intended = self._aep[leg].copy()
            swing.candidates = self._candidates(leg, swing.intended, swing.refused)
            off_target = np.hypot(*(swing.target[:2] - swing.foot[:2])) > 0.5 * self._spacing
            if swing.phase is SwingPhase.LOWER and off_target:
                swing.restart()

    # ---- legs -----------------------------------------------------------------------------
    def _touchdowns(self, obs: Observation) -> bool:
        touched = False
        for leg in list(self._swings):
            swing = self._swings[leg]
            if swing.phase is SwingPhase.LIFT or not obs.contact[leg]:
                continue
            self._feet[leg] = obs.feet_in_body[leg]
            self._stance[leg] = True
            del self._swings[leg]
            self._steps += 1
            touched = True
        return touched

    def _bearing_feet(self, t: float, contact: NDArray[np.bool_]) -> NDArray[np.bool_]:
        """Supporting legs whose feet sense contact; re-step those that lost it for good.

        On a real or physically simulated robot a supporting foot can slide off an edge or
        into a hole. A supporting leg whose contact has been off for ``contact_loss_time``
        has lost its foothold: it swings again to a new one (counted as a retry), when its
        neighbours are supporting. Short dropouts of the sensor are ignored.
        """
        cfg = self.config
        for leg in range(self.robot.n_legs):
            if not self._stance[leg] or contact[leg]:
                self._lost_since[leg] = None
            elif self._lost_since[leg] is None:
                self._lost_since[leg] = t
        for leg in range(self.robot.n_legs):
            since = self._lost_since[leg]
            if since is None or t - since < cfg.contact_loss_time:
                continue
            if self._stance[self._neighbours[leg]].all() and self._stance.sum() > 3:
                self._start_swing(leg)
                self._retries += 1
                self._lost_since[leg] = None
        # The feet that sense contact now, strictly (the catch reflex uses them).
        self._sensed = self._stance & contact
        return self._sensed if self._sensed.sum() >= 3 else self._stance.copy()

    def _catch_if_tipping(
        self, t: float, dt: float, roll: float, pitch: float, gravity: Array, com: Array
    ) -> None:
        """Put swinging feet straight down when the sensed support no longer holds the body.

        A foot that landed on the rim of a hole can slide in once it is loaded. When the body
        tilts faster than ``tip_rate`` beyond what the posture balance commanded, while the
        feet that sense contact leave the centre of mass outside their polygon, for
        ``catch_time``, every swinging foot still in the air is lowered where it is, to
        catch the robot; it then steps on from there as usual.
        """
        attitude = np.array([roll, pitch])
        previous, self._attitude = self._attitude, attitude
        if not self._swings or previous is None or dt <= 0.0:
            self._tipping_since = None
            return
        # Tilting that the posture balance did not command: the feet rotated by (droll,
        # dpitch) in the body frame turn the body by about minus that.
        unexpected = (attitude - previous) + self._commanded_tilt
        tilting = float(np.max(np.abs(unexpected))) > self.config.tip_rate * dt
        margin = static_margin(com, self._feet[self._sensed], gravity)
        if margin >= 0.0 or not tilting:
            self._tipping_since = None
            return
        if self._tipping_since is None:
            self._tipping_since = t
        if t - self._tipping_since < self.config.catch_time:
            return
        for swing in self._swings.values():
            if swing.phase is not SwingPhase.LOWER or len(swing.candidates) != 1:
                swing.candidates = np.array([[swing.foot[0], swing.foot[1], swing.liftoff[2]]])
                swing.retrying = True
                swing.set_phase(SwingPhase.LOWER)
        self._catches += 1
        self._tipping_since = None

    def _lags(self) -> Array:
        if self._command is not None and self._command.is_stop:
            return np.hypot(*(self._feet[:, :2] - self._refs[:, :2]).T)
        return lag(self._feet[:, :2], self._refs[:, :2], self._twist)

    def _lift_legs(self, t: float, gravity: Array, com: Array) -> list[int]:
        cfg = self.config
        lags = self._lags()
        distance = np.hypot(*(self._aep[:, :2] - self._feet[:, :2]).T)
        threshold = cfg.min_step
        if self._command is not None and self._command.is_stop:
            threshold = max(cfg.min_step, 0.3 * float(np.min(self._ws.radius)))
        if self._periodic is not None:
            return self._lift_on_schedule(t, gravity, com, lags, distance >= threshold)
        tolerance = cfg.lag_tolerance * self._stroke
        candidates = neighbour_winners(lags, self._stance, self._neighbours, tolerance)
        candidates &= distance >= threshold
        ready = np.zeros_like(candidates)
        for i in range(self.robot.n_legs):
            if candidates[i]:
                since = self._eligible_since[i]
                if since is None:
                    self._eligible_since[i] = since = t
                ready[i] = t - since >= cfg.duty_delay - 1e-12
            else:
                self._eligible_since[i] = None
        # A leg being unloaded keeps its turn while the sway, which changes every lag,
        # brings the body over the other feet.
        keep = self._unload
        if (
            keep is not None
            and self._stance[keep]
            and not self._swings
            and distance[keep] >= threshold
        ):
            ready[keep] = True
        if not ready.any():
            self._unload = None
            return []

        def margin(support: NDArray[np.bool_]) -> float:
            return static_margin(com, self._feet[support & self._bearing], gravity)

        lifted = choose_lifts(
            ready, lags, self._stance, margin, cfg.stability_margin, self._neighbours
        )
        for leg in lifted:
            self._start_swing(leg)
        blocked = [i for i in np.flatnonzero(ready) if i not in lifted]
        if not blocked or self._swings:
            self._unload = None
        elif keep not in blocked:
            self._unload = max(blocked, key=lambda k: lags[k])
        return lifted

    def _lift_on_schedule(
        self, t: float, gravity: Array, com: Array, lags: Array, worth: NDArray[np.bool_]
    ) -> list[int]:
        """Fixed-phase gaits: lift each leg when its phase comes.

        The pattern is fixed, so there is no stability check before a lift (that check is
        part of the free gait's step rule); only a lift that would leave fewer than three
        feet on the ground waits. A leg whose turn comes while it is still swinging lifts
        as soon as it lands; its next turn stays on the gait's grid. A turn whose step
        would be pointless (stop command) is skipped.
        """
        gait = self._periodic
        assert gait is not None
        period = gait.cycle_time(self.config.swing_time)
        if self._next_lift is None:
            self._next_lift = gait.first_lifts(t, self.config.swing_time)
        due = self._stance & (t >= self._next_lift - 1e-9)
        skipped = due & ~worth
        if skipped.any():
            self._next_lift[skipped] = gait.next_lifts(self._next_lift[skipped], t, period)
            due &= worth

        lifted = choose_lifts(due, lags, self._stance, lambda _: 0.0, -np.inf)
        for leg in lifted:
            self._start_swing(leg)
            self._next_lift[leg] = gait.next_lifts(
                np.array([self._next_lift[leg]]), t + 1e-9, period
            )[0]
        self._unload = None
        return lifted

    def _start_swing(self, leg: int) -> None:
        cfg = self.config
        foot = self._feet[leg].copy()
        apex = min(max(foot[2], self._refs[leg, 2]) + cfg.step_height, self._limits.top_z[leg])
        intended = self._aep[leg].copy()
        swing = Swing(
            foot=foot,
            liftoff=foot.copy(),
            intended=intended,
            candidates=self._candidates(leg, intended, []),
            apex_z=apex,
        )
        self._swings[leg] = swing
        self._stance[leg] = False
        self._eligible_since[leg] = None

    def _candidates(self, leg: int, intended: Array, refused: list[Array]) -> Array:
        """Footholds around the intended AEP, nearest first, inside the workspace, not refused."""
        pts = np.empty((len(self._pattern), 3))
        pts[:, :2] = intended[:2] + self._pattern
        pts[:, 2] = intended[2]
        ok = (
            self._ws.horizontal_excess(
                np.broadcast_to(pts[:, None, :], (len(pts), self.robot.n_legs, 3))
            )[:, leg]
            <= -_INSIDE
        )
        # A refused spot says the ground is likely missing around it too: candidates clear of
        # every refused spot by hole_clearance come first, then those merely not on one.
        near = np.full(len(pts), np.inf)
        for bad in refused:
            near = np.minimum(near, np.hypot(*(pts[:, :2] - bad[:2]).T))
        clear = ok & (near > self.config.hole_clearance)
        close = ok & ~clear & (near > 0.3 * self.config.hole_clearance)
        return np.concatenate([pts[clear], pts[close]])

    def _reachable_foothold(self, leg: int, point: Array) -> bool:
        centre = self._ws.centre[leg]
        return bool(np.hypot(*(point[:2] - centre[:2])) <= self._ws.radius[leg] - _INSIDE)

    def _refuse(self, leg: int, swing: Swing) -> None:
        """No ground under the foot: remember the spot and try the next foothold."""
        self._retries += 1
        swing.retries += 1
        swing.refused.append(swing.foot.copy())
        if len(swing.candidates):
            swing.candidates = self._candidates(leg, swing.intended, swing.refused)
            if not len(swing.candidates) and not self._reachable_foothold(leg, swing.liftoff):
                # The body moved on and the lift-off point is out of reach: search anew.
                swing.refused = [swing.foot.copy()]
                swing.candidates = self._candidates(leg, swing.intended, swing.refused)
        else:
            # Even the lift-off point was refused (the ground changed): start the search anew.
            swing.refused = [swing.foot.copy()]
            swing.candidates = self._candidates(leg, swing.intended, [])
        # Out of a hole, the foot need only clear the surrounding ground, which is at about
        # the reference height, before it moves to the next candidate.
        swing.apex_z = min(
            max(swing.liftoff[2], self._refs[leg, 2]) + 0.5 * self.config.step_height,
            self._limits.top_z[leg],
        )
        swing.restart(retry=True)

    # ---- body -----------------------------------------------------------------------------
    @staticmethod
    def _gravity(roll: float, pitch: float) -> Array:
        """Gravity direction in the body frame from the IMU's roll and pitch."""
        return (rot_y(pitch) @ rot_x(roll)).T @ np.array([0.0, 0.0, -1.0])

    def _com(self, feet: Array) -> Array:
        q, _ = self.robot.ik(feet)
        return self.robot.com_in_body(q)

    def _balance(self, dt: float, gravity: Array, com: Array) -> tuple[Array, bool, bool]:
        """The body step of this tick as the rigid transform of the supporting feet.

        Returns ``(transform, progressing, blocked)``: whether the planar motion moved the
        body, and whether it was cut short by a workspace or stability limit.
        """
        cfg = self.config
        stance = self._stance
        feet = self._feet
        if dt <= 0.0 or stance.sum() < 3:
            return np.eye(4), False, False
        gain = min(1.0, dt / cfg.balance_time_constant)
        # Posture and margins from the feet that really bear: a stance foot whose touch
        # sensor is off says nothing about the ground.
        bearing = self._bearing
        support = feet[bearing]

        # Posture: references under each supporting foot at the body height, so that only
        # the vertical misfit tilts or lifts the body (see docs/controller.md).
        level_refs = support.copy()
        level_refs[:, 2] = self._refs[bearing, 2]
        g = free_gradient(support, level_refs)[2:5]
        h = free_curvature(support)[2:5]
        limits = np.array([cfg.height_rate, cfg.attitude_rate, cfg.attitude_rate]) * dt
        dz, droll, dpitch = rate_limited_step(g, h, limits, gain)
        self._commanded_tilt = np.array([droll, dpitch])
        posture_rot = rot_y(dpitch) @ rot_x(droll)

        planar_rot, planar_shift = np.eye(3), np.zeros(3)
        if self._escape_until is not None or cfg.balance == "free":
            g6 = free_gradient(feet, self._refs)
            h6 = free_curvature(feet)
            lim = np.array([cfg.speed, cfg.speed, cfg.yaw_rate]) * dt
            dx, dy, dyaw = rate_limited_step(g6[[0, 1, 5]], h6[[0, 1, 5]], lim, gain)
            planar_rot, planar_shift = rot_z(dyaw), np.array([dx, dy, 0.0])
        elif self._rate > 0.0:
            gu = progress_gradient(feet, self._refs, self._twist)
            hu = progress_curvature(feet, self._twist)
            du = float(
                rate_limited_step(
                    np.array([gu]), np.array([hu]), np.array([self._rate * dt]), gain
                )[0]
            )
            theta, shift = planar_exp(self._twist, -du)
            planar_rot, planar_shift = rot_z(theta), np.array([shift[0], shift[1], 0.0])
        # The balance motion, then a correction: the unloading sway or the return to the
        # path. If the two together would break a limit, each alone is tried.
        extra = np.zeros(3)
        if self._unload is not None and not self._swings:
            extra = self._unload_shift(self._unload, com, dt)
        elif cfg.balance == "trajectory" and self._escape_until is None and self._rate > 0.0:
            extra = self._path_return(dt)
        options = [(planar_rot, planar_shift + extra)]
        if np.any(extra):
            options += [(planar_rot, planar_shift), (np.eye(3), extra)]

        def size(rot: Array, shift: Array) -> float:
            return float(np.hypot(*shift[:2])) + self._length * abs(
                np.arctan2(rot[1, 0], rot[0, 0])
            )

        wanted = size(*options[0])
        before_excess = self._ws.excess(feet)[stance]
        before_margin = static_margin(com, support, gravity)
        for rot, shift in options:
            for scale in (1.0, 0.5, 0.25, 0.125):
                transform = self._compose(dz, posture_rot, rot, shift, scale)
                if self._feasible(transform, stance, before_excess, before_margin, gravity, com):
                    moved = scale * size(rot, shift)
                    progressing = moved > 1e-7
                    return transform, progressing, wanted > 1e-7 and moved < wanted - 1e-12
        transform = self._compose(dz, posture_rot, np.eye(3), np.zeros(3), 1.0)
        if self._feasible(transform, stance, before_excess, before_margin, gravity, com):
            return transform, False, wanted > 1e-7
        return np.eye(4), False, wanted > 1e-7

    @staticmethod
    def _compose(
        dz: float, posture_rot: Array, planar_rot: Array, planar_shift: Array, scale: float
    ) -> Array:
        """Eq. 6: ``Tz(z) M(gamma) Ry(theta) Rx(psi)`` with the planar part scaled."""
        if scale != 1.0:
            angle = scale * np.arctan2(planar_rot[1, 0], planar_rot[0, 0])
            planar_rot, planar_shift = rot_z(angle), scale * planar_shift
        t = np.eye(4)
        t[:3, :3] = planar_rot @ posture_rot
        t[:3, 3] = planar_shift + np.array([0.0, 0.0, dz])
        return t

    def _feasible(
        self,
        transform: Array,
        stance: NDArray[np.bool_],
        before_excess: Array,
        before_margin: float,
        gravity: Array,
        com: Array,
    ) -> bool:
        """No supporting foot leaves its workspace and the robot stays statically stable.

        The centre of mass is taken where it is before the move: one tick shifts it by well
        under a millimetre in the body frame, and it is computed afresh every tick.
        """
        moved = self._feet.copy()
        moved[stance] = transform_points(transform, moved[stance])
        excess = self._ws.excess(moved)[stance]
        if np.any((excess > 0.0) & (excess > before_excess + 1e-12)):
            return False
        margin = static_margin(com, moved[self._bearing], transform[:3, :3] @ gravity)
        return margin >= self.config.min_margin or margin >= before_margin - 1e-12

    def _path_return(self, dt: float) -> Array:
        """Feet shift that brings the body back onto the commanded path.

        Trajectory balance keeps the body on its arc; only a deadlock escape or an unloading
        sway can leave it, and this term returns the body to the arc afterwards, at half the
        speed limit. The path is the command's arc from the body pose where it began,
        followed by odometry of the controller's own body motions.
        """
        rel = np.linalg.inv(self._path_start) @ self._odom
        p = rel[:2, 2]
        vx, vy, omega = self._twist
        if abs(omega) * 1e3 < np.hypot(vx, vy):
            direction = np.array([vx, vy]) / np.hypot(vx, vy)
            closest = (p @ direction) * direction
        elif np.hypot(vx, vy) < 1e-9:
            closest = np.zeros(2)
        else:
            centre = np.array([-vy, vx]) / omega
            radial = p - centre
            dist = float(np.hypot(*radial))
            closest = centre + radial * (np.hypot(*centre) / dist) if dist > 1e-12 else p
        deviation = rel[:2, :2].T @ (p - closest)
        size = float(np.hypot(*deviation))
        if size < 1e-6:
            return np.zeros(3)
        step = min(size, 0.5 * self.config.speed * dt)
        return np.array([deviation[0], deviation[1], 0.0]) * (step / size)

    def _unload_shift(self, leg: int, com: Array, dt: float) -> Array:
        """Shift the body toward the centroid of the support left when ``leg`` lifts.

        Used only when a leg may step but its lift would leave the robot unstable (on four
        legs, always): the feet move opposite to the desired body shift.
        """
        support = self._stance.copy()
        support[leg] = False
        centroid = self._feet[support].mean(axis=0)
        offset = centroid[:2] - com[:2]
        # Never sway backwards along the motion: that would undo the progress just made
        # and push the feet that stepped last out of their workspaces.
        heading = self._twist[:2]
        speed = float(np.hypot(*heading))
        if speed > 1e-9 and self._rate > 0.0:
            along = float(offset @ heading) / speed**2
            if along < 0.0:
                offset = offset - along * heading
        dist = float(np.hypot(*offset))
        if dist < 1e-9:
            return np.zeros(3)
        step = min(dist, self.config.speed * dt)
        return -np.array([offset[0], offset[1], 0.0]) * (step / dist)


def _planar_inverse(feet_transform: Array) -> Array:
    """Planar (SE(2)) body motion that a 4x4 feet transform implies: its inverse, yaw and x-y."""
    yaw = np.arctan2(feet_transform[1, 0], feet_transform[0, 0])
    c, s = np.cos(yaw), np.sin(yaw)
    tx, ty = feet_transform[0, 3], feet_transform[1, 3]
    return np.array([[c, s, -(c * tx + s * ty)], [-s, c, -(-s * tx + c * ty)], [0.0, 0.0, 1.0]])
