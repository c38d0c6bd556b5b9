"""Swing legs: lift, transfer, lower until contact, and the foothold search.

A swing has three phases, all in the body frame: LIFT straight up to the apex, TRANSFER
horizontally to the target above the chosen foothold, LOWER straight down until the foot
senses contact (slowly near the height where it expects the ground, so it lands softly). A
foot that reaches the bottom of its workspace without contact has found no support there
(a hole, a forbidden cell): it is lifted again and sent to the next candidate around the
intended AEP (with ``probe_depth`` set, only that far below the ground it left). Every
swing ends: when its candidates or its budget (time, refusals) run out, the foot returns
to where it lifted off, the one point known to bear it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from freegait.geometry import transform_points

Array = NDArray[np.float64]


#: A swinging foot this far [m] below both its lift-off point and its target is in a hole.
HOLE_DEPTH_M = 0.01


#: Below this vertical component of "up" in the body frame the body is too far over for a
#: climb height along gravity to mean anything.
UPRIGHT_MIN = 0.5


def climb_z(points_xy: Array, ground_feet: Array, up: Array, step_height: float) -> float:
    """Body-frame height [m] at which a foot over every point of ``points_xy`` (k, 2) [m]
    stands ``step_height`` [m] above the highest of ``ground_feet`` (m, 3) [m], heights
    measured along ``up`` (the unit vertical in the body frame, from the IMU).

    A foot climbing out of a hole moves along the body's z: with the body tilted toward the
    hole, a height fixed in the body frame can stay below the rim. ``-inf`` (no constraint)
    without ground feet or with the body too far over (``up[2] <`` :data:`UPRIGHT_MIN`).
    """
    if not len(ground_feet) or up[2] < UPRIGHT_MIN:
        return -np.inf
    ground = float(np.max(ground_feet @ up)) + step_height
    return float(np.max((ground - points_xy @ up[:2]) / up[2]))


def above_ground(foot: Array, ground_feet: Array, up: Array, clearance: float) -> bool:
    """Whether ``foot`` (3,) [m] stands more than ``clearance`` [m] above the highest of
    ``ground_feet`` (m, 3) [m], heights along ``up`` (the unit vertical in the body frame):
    a probe that ends there is in the air, not over a hole (``False`` without ground feet)."""
    if not len(ground_feet):
        return False
    return float(foot @ up) > float(np.max(ground_feet @ up)) + clearance


class SwingPhase(Enum):
    LIFT = "lift"
    TRANSFER = "transfer"
    LOWER = "lower"


def search_pattern(radius: float, rings: int) -> Array:
    """Offsets (m, 2) [m] tried around an intended foothold, nearest first.

    The intended point itself, then ``rings`` rings of ``6k`` points at radius
    ``k * radius / rings``, each ring rotated half a spacing from the last so successive
    rings fill each other's gaps.
    """
    pts = [np.zeros((1, 2))]
    for k in range(1, rings + 1):
        count = 6 * k
        angles = (np.arange(count) + 0.5 * (k % 2)) * 2.0 * np.pi / count
        rad = k * radius / rings
        pts.append(np.stack([rad * np.cos(angles), rad * np.sin(angles)], axis=1))
    return np.concatenate(pts)


@dataclass
class Swing:
    """State of one swinging leg. Points are in the body frame and are moved with the body.

    Attributes:
        foot: commanded foot position [m].
        liftoff: where the foot left the ground [m]: the fallback foothold.
        intended: intended AEP [m].
        candidates: footholds still to try, best first (k, 3) [m]; empty means going back
            to ``liftoff``.
        apex_z: transfer height [m].
        phase: current phase.
        retries: refused footholds in this swing.
        elapsed: time [s] since the current attempt began (lift-off or the last refusal).
        phase_time: time [s] since the current phase began.
        retrying: this attempt follows a refused foothold.
        refused_xy: refused spots (x, y) [m] in the odometry frame, fixed on the ground.
        age: time [s] since lift-off.
        catches: times the catch reflex lowered this swing.
        aborting: the swing gave up its search and returns to its lift-off point.
        liftoff_bears: the lift-off point is known to bear; false for a re-step of a lost
            foothold and once the ground refused the lift-off point: such a swing has
            nowhere to go back to and searches on until it lands.
        ground_fixed: the candidates are spots on the ground, moved with the body like the
            lift-off point (a crawl plans them against the other feet, controller/crawl.py),
            instead of body-frame targets.
        reaching: the attempt ended at its floor in the air, above the ground the feet that
            sense it stand on (the body is tipped away from the foot): it waits there for the
            ground instead of being refused.
    """

    foot: Array
    liftoff: Array
    intended: Array
    candidates: Array
    apex_z: float
    phase: SwingPhase = SwingPhase.LIFT
    retries: int = 0
    elapsed: float = 0.0
    phase_time: float = 0.0
    retrying: bool = False
    refused_xy: list[tuple[float, float]] = field(default_factory=list)
    age: float = 0.0
    catches: int = 0
    aborting: bool = False
    liftoff_bears: bool = True
    ground_fixed: bool = False
    reaching: bool = False

    def set_phase(self, phase: SwingPhase) -> None:
        self.phase = phase
        self.phase_time = 0.0

    def restart(self, retry: bool = False) -> None:
        """Begin a new attempt: lift again, with the swing timing started afresh.

        A retry out of a hole moves only once clear of the ground, then straight to the
        next candidate at the nominal transfer speed (it is a short hop, not a step).
        """
        self.set_phase(SwingPhase.LIFT)
        self.elapsed = 0.0
        self.retrying = retry
        self.reaching = False

    @property
    def target(self) -> Array:
        """Current foothold target [m]: the best remaining candidate, else the lift-off point."""
        return self.candidates[0] if len(self.candidates) else self.liftoff

    def move_with_body(self, feet_transform: Array) -> None:
        """Carry the lift-off point along when the body moves by ``feet_transform``.

        It is fixed on the ground, so in the body frame it moves like the supporting feet.
        The foot itself, the intended AEP and the candidates (unless ``ground_fixed``) are
        body-frame targets; refused spots are kept in the odometry frame and need no update.
        A foot that has gone down into a hole (below both its lift-off point and its target
        by ``HOLE_DEPTH_M``) is held where it is on the ground while it is lowered or lifted
        out, so the body's motion does not drag it against the hole's wall.
        """
        self.liftoff = transform_points(feet_transform, self.liftoff)
        if self.ground_fixed and len(self.candidates):
            self.candidates = transform_points(feet_transform, self.candidates)
        if self.in_hole():
            self.foot[:2] = transform_points(feet_transform, self.foot)[:2]

    @property
    def searching(self) -> bool:
        """The swing searches among holes: the ground refused it, or it is a re-step with
        no lift-off point to go back to."""
        return self.retries > 0 or not self.liftoff_bears

    def in_hole(self) -> bool:
        """The foot is below any ground it expected, going down or climbing out."""
        vertical = self.phase is SwingPhase.LOWER or (
            self.phase is SwingPhase.LIFT and self.retrying
        )
        floor = min(float(self.liftoff[2]), float(self.target[2])) - HOLE_DEPTH_M
        return vertical and float(self.foot[2]) < floor


@dataclass(frozen=True)
class SwingLimits:
    """Timing and speeds of a swing, derived from the controller's swing time and step height.

    A nominal swing of duration ``swing_time`` lifts for its first quarter, lowers for its
    last quarter, and moves horizontally from 10 % to 90 % of it at constant speed, so the
    body, which follows the swinging feet through balance, moves smoothly.

    Attributes:
        swing_time: nominal swing duration [s].
        vertical_speed: lift and lowering speed [m/s].
        horizontal_speed: least transfer speed [m/s] (a nominal stroke over the transfer).
        bottom_z: (n,) lowest foot height [m] of each workspace (body frame).
        top_z: (n,) highest foot height [m] of each workspace.
        reference_z: (n,) reference foot heights [m] (body frame).
        probe_depth: how far [m] a retry goes below the ground its foot left (or its
            reference height, if lower) before it is refused; 0: down to the bottom.
        climb_speed: vertical speed [m/s] of a retry's climb out of a hole (``None``:
            ``vertical_speed``). Nothing can be met on the way up, so it may be faster than
            a lowering foot, which must touch the ground softly.
        landing_band: a lowering foot less than this height [m] above its target's goes
            down at ``landing_speed``: where the ground is expected, the foot touches it
            softly; below that height (into a hole, down a step) it hurries on (0: never).
        landing_speed: lowering speed [m/s] inside ``landing_band``.
    """

    swing_time: float
    vertical_speed: float
    horizontal_speed: float
    bottom_z: Array
    top_z: Array
    reference_z: Array
    probe_depth: float = 0.0
    climb_speed: float | None = None
    landing_band: float = 0.0
    landing_speed: float = 0.0

    @cached_property
    def bottom_z_list(self) -> list[float]:
        """:attr:`bottom_z` as plain floats."""
        return [float(z) for z in self.bottom_z]

    @cached_property
    def reference_z_list(self) -> list[float]:
        """:attr:`reference_z` as plain floats."""
        return [float(z) for z in self.reference_z]

    def floor_z(self, swing: Swing, leg: int) -> float:
        """Lowest height [m] (body frame) the current attempt of ``leg``'s swing goes down
        to: the workspace's bottom, or for a retry ``probe_depth`` below the ground the foot
        left (its reference height, if lower), never below the workspace's bottom."""
        bottom = self.bottom_z_list[leg]
        if not swing.retrying or self.probe_depth <= 0.0:
            return bottom
        ground = min(float(swing.liftoff[2]), self.reference_z_list[leg])
        return max(bottom, ground - self.probe_depth)

    @property
    def xy_start(self) -> float:
        return 0.1 * self.swing_time

    @property
    def xy_end(self) -> float:
        return 0.9 * self.swing_time

    @property
    def lower_start(self) -> float:
        return 0.75 * self.swing_time

    @property
    def landing_time(self) -> float:
        """Time [s] the soft landing adds to a swing onto ground at its target's height: the
        band above that height crossed at ``landing_speed`` instead of ``vertical_speed``."""
        if self.landing_band <= 0.0 or self.landing_speed <= 0.0:
            return 0.0
        return self.landing_band * (1.0 / self.landing_speed - 1.0 / self.vertical_speed)

    @property
    def duration(self) -> float:
        """Nominal duration [s] of a swing onto ground at its target's height."""
        return self.swing_time + self.landing_time


def advance(swing: Swing, leg: int, dt: float, limits: SwingLimits) -> bool:
    """Move a swing foot by one tick.

    Returns True when the foot has stood a whole tick at the bottom of its attempt
    (:meth:`SwingLimits.floor_z`: the workspace's bottom, or a retry's shallower probe) without
    sensing contact: the ground refused it.
    """
    foot = swing.foot
    swing.elapsed += dt
    swing.age += dt
    swing.phase_time += dt
    # Plain floats (the same operations as on the array), written back at the end.
    fx, fy, fz = foot.tolist()
    bottom = limits.floor_z(swing, leg)
    if swing.phase is SwingPhase.LIFT:
        up = limits.vertical_speed
        if swing.retrying and limits.climb_speed is not None:
            up = limits.climb_speed
        fz = min(fz + up * dt, swing.apex_z)
        if fz >= swing.apex_z - 1e-9:
            swing.set_phase(SwingPhase.TRANSFER)
    at_bottom = swing.phase is SwingPhase.LOWER and fz <= bottom + 1e-9
    if swing.phase is SwingPhase.LOWER:
        down = limits.vertical_speed
        if 0.0 < fz - float(swing.target[2]) < limits.landing_band:
            down = limits.landing_speed
        fz = max(fz - down * dt, bottom)
    moves = (
        swing.phase is not SwingPhase.LIFT if swing.retrying else swing.elapsed > limits.xy_start
    )
    foot[2] = fz  # what in_hole() reads
    if moves and not swing.in_hole():
        target = swing.target
        tx, ty = float(target[0]), float(target[1])
        dx, dy = tx - fx, ty - fy
        dist = abs(complex(dx, dy))  # hypot
        time_left = limits.xy_end - swing.elapsed + dt
        speed = limits.horizontal_speed
        if time_left > dt and not swing.retrying:
            speed = max(speed, dist / time_left)
        step = speed * dt
        if dist <= step:
            fx, fy = tx, ty
        else:
            share = step / dist
            fx, fy = fx + dx * share, fy + dy * share
        due = swing.retrying or swing.elapsed >= limits.lower_start - 1e-9
        if swing.phase is SwingPhase.TRANSFER and due:
            # Lower once the foot will be over its target by the time it reaches the ground.
            lower_time = (fz - bottom) / limits.vertical_speed
            if dist - step <= speed * max(lower_time, dt):
                swing.set_phase(SwingPhase.LOWER)
    foot[0], foot[1], foot[2] = fx, fy, fz
    # Refused only after a whole tick at the bottom, so a contact made there is sensed first.
    return at_bottom
