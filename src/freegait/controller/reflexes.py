"""Reflexes for a physical robot: re-stepping a lost foothold, and catching a tipping body.

Neither is in the paper, whose simulation has no slip; on a real or physically simulated
robot a supporting foot can slide off an edge or into a hole (docs/controller.md).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from freegait.controller.config import ControllerConfig
from freegait.controller.legs import Legs
from freegait.controller.swing import SwingPhase
from freegait.stability import static_margin

Array = NDArray[np.float64]

#: Fewest feet that can hold the robot statically.
MIN_SUPPORT = 3
#: A swing refused this often, or lasting this many nominal swings, is failing: a lost
#: foothold beside it outranks it.
FAILING_REFUSALS = 2
FAILING_SWINGS = 2.0


def median_of_few(values: list[float]) -> float:
    """The median of a few numbers, as :func:`numpy.median` computes it (the middle one, or
    the two middle ones' sum halved), without its array machinery: a tick asks for one."""
    ordered = sorted(values)
    half = len(ordered) // 2
    if len(ordered) % 2:
        return ordered[half]
    return (ordered[half - 1] + ordered[half]) / 2.0


class LostFootholdReflex:
    """A supporting leg whose contact has been off for ``contact_loss_time`` steps again.

    Short dropouts of the sensor are ignored. While the sensor is off the foot is pushed
    down (body -z) at ``press_depth / contact_loss_time``, by at most ``press_depth`` in
    one support phase and never below the workspace's bottom: a position-controlled foot
    that the body's motion unloaded, or that slid a little, finds the ground again instead
    of being lifted; one that finds nothing within ``press_depth`` has lost its foothold.
    The leg re-steps (counted as a retry) when more than three feet support, its ring
    neighbours support and the feet known to bear hold the body without it. A lost
    foothold outranks a neighbour's failing swing (refused twice, or in the air for two
    nominal swings): that swing is aborted to its lift-off point so that the lost leg's
    turn comes. A lost leg whose re-step waits only for the margin is ``waiting``: the body
    sways over the feet known to bear for it, as for a blocked lift (BodyMotion), instead
    of for a neighbour's turn, whose sway can hold the body at the edge of that support.

    A foot can also lose its foothold with its sensor on: landed on a hole's rim, it slides
    in along the wall, touching it. Feet that stand on the ground keep their heights along
    gravity relative to each other whatever the body does, so a supporting foot that sank
    ``sink_depth`` below the other feet that sense contact since it touched down (tick by
    tick, against their median) has lost its foothold at once, and so has a foot with its
    sensor off that goes down as far (no ground holds it); neither is pressed down.

    Attributes:
        resteps: re-steps since reset.
        waiting: the lost leg whose re-step waits for the static margin, if any.
    """

    def __init__(
        self, config: ControllerConfig, neighbours: NDArray[np.int64], bottom_z: Array
    ) -> None:
        self._config = config
        self._neighbours = neighbours
        self._bottom_z = bottom_z
        self._lost_since: list[float | None] = [None] * len(neighbours)
        self._pressed = np.zeros(len(neighbours))
        # Each supporting foot's height [m] along gravity last tick (NaN: not supporting),
        # how far it sank against the feet that sense contact, and which sank too far.
        self._height = np.full(len(neighbours), np.nan)
        self._sunk = np.zeros(len(neighbours))
        self.sinking = np.zeros(len(neighbours), dtype=bool)
        self.resteps = 0
        self.waiting: int | None = None

    def reset(self) -> None:
        self._lost_since = [None] * len(self._neighbours)
        self._pressed[:] = 0.0
        self._height[:] = np.nan
        self._sunk[:] = 0.0
        self.sinking[:] = False
        self.resteps = 0
        self.waiting = None

    def _judge_sinking(self, legs: Legs, contact: NDArray[np.bool_], up: Array) -> None:
        """Accumulate each supporting foot's height change since last tick against the
        median change of the supporting feet that sense contact (``up``: the unit vertical
        in the body frame); a foot pressed down last tick was recorded after the press."""
        height = legs.feet @ up
        planted = legs.stance & ~np.isnan(self._height)
        felt = planted & contact
        if int(np.count_nonzero(felt)) >= 2:
            change = height - self._height
            self._sunk[planted] += change[planted] - median_of_few(change[felt].tolist())
        self._sunk[~legs.stance] = 0.0
        self.sinking &= legs.stance
        self.sinking |= legs.stance & (self._sunk < -self._config.sink_depth)

    def _press(
        self, leg: int, legs: Legs, dt: float, tipping: bool, reach_below: float = 0.0
    ) -> None:
        """Push an unfelt supporting foot down toward the ground it lost; by ``press_depth``
        at most, or to the workspace's bottom while the robot is ``tipping`` (fewer than
        three feet sense the ground: the feet on the raised side hang in the air, and
        reaching the ground puts the body back on them)."""
        cfg = self._config
        room = legs.feet[leg, 2] - (self._bottom_z[leg] - reach_below)
        if not tipping:
            room = min(cfg.press_depth - self._pressed[leg], room)
        step = min(cfg.press_depth / cfg.contact_loss_time * dt, room)
        if step > 0.0:
            legs.feet[leg, 2] -= step
            self._pressed[leg] += step

    def _failing(self, age: float, refusals: int) -> bool:
        """A swing that has been refused twice or lasted two nominal swings is failing."""
        return refusals >= FAILING_REFUSALS or age >= FAILING_SWINGS * self._config.swing_time

    def lost(self, t: float) -> list[int]:
        """Supporting legs whose foothold has been lost for good at time ``t`` [s]."""
        limit = self._config.contact_loss_time
        return [
            leg for leg, since in enumerate(self._lost_since)
            if since is not None and t - since >= limit
        ]

    def update(
        self,
        t: float,
        dt: float,
        legs: Legs,
        contact: NDArray[np.bool_],
        lift: Callable[[int], None],
        abort: Callable[[int], None],
        stable_without: Callable[[int], bool] = lambda leg: True,
        gravity: Array | None = None,
        reach_below: float = 0.0,
    ) -> None:
        """Press unfelt supporting feet down (to ``reach_below`` [m] under the workspace's
        bottom while the body is being levelled); re-step lost footholds through ``lift``
        (aborting failing neighbours' swings through ``abort``) when the robot stays
        stable without them (``stable_without``); then judge ``legs.sensed`` and
        ``legs.bearing``. ``gravity`` (body frame) lets sinking feet be judged."""
        up = None
        if gravity is not None and self._config.sink_depth > 0.0:
            up = -gravity / np.linalg.norm(gravity)
            self._judge_sinking(legs, contact, up)
            if self.sinking.any():
                contact = contact & ~self.sinking
        tipping = int(np.count_nonzero(legs.stance & contact)) < MIN_SUPPORT
        for leg in range(legs.n):
            if not legs.stance[leg]:
                self._pressed[leg] = 0.0
            if not legs.stance[leg] or contact[leg]:
                self._lost_since[leg] = None
                continue
            if self.sinking[leg]:
                if self._lost_since[leg] is None:
                    self._lost_since[leg] = t - self._config.contact_loss_time
                continue
            if self._lost_since[leg] is None:
                self._lost_since[leg] = t
            self._press(leg, legs, dt, tipping, reach_below)
        if up is not None:
            self._height = np.where(legs.stance, legs.feet @ up, np.nan)
        self.waiting = None
        for leg in self.lost(t):
            if not legs.stance[leg] or legs.stance.sum() <= MIN_SUPPORT:
                continue
            if legs.stance[self._neighbours[leg]].all():
                if not stable_without(leg):
                    if self.waiting is None:
                        self.waiting = leg
                    continue
                lift(leg)
                self.resteps += 1
                self._lost_since[leg] = None
                continue
            for other in self._neighbours[leg]:
                swing = legs.swings.get(int(other))
                failing = swing is not None and self._failing(swing.age, swing.retries)
                if swing is not None and failing and not swing.aborting:
                    abort(int(other))
        legs.sensed = legs.stance & contact
        if legs.sensed.sum() >= MIN_SUPPORT:
            legs.bearing = legs.sensed
            return
        # Fewer than three feet sense: trust the supporting feet whose sensor has not been
        # off for good. A foot pressed to the bottom of its workspace in a hole must not
        # pull the body's posture down toward the hole (docs/controller.md).
        held = legs.stance.copy()
        for leg in self.lost(t):
            held[leg] = False
        legs.bearing = held if held.sum() >= MIN_SUPPORT else legs.stance.copy()


class CatchReflex:
    """Put swinging feet down at once when the bearing feet no longer hold the body.

    A foot that landed on the rim of a hole can slide in once it is loaded. When the body
    tilts faster than ``tip_rate`` beyond what the posture balance commanded, while the
    feet that sense contact leave the centre of mass outside their polygon, for
    ``catch_time``, every swinging foot still in the air is lowered onto its nearest
    candidate not yet refused (or its lift-off point) to catch the robot. Fewer than three
    sensed feet are not judged as if they were all that holds the robot (their "polygon"
    says nothing): the unexpected tilt alone then decides. The reflex then rests for
    ``catch_refractory_time`` and lowers one swing at most ``catch_budget`` times.

    Attributes:
        catches: times the reflex fired since reset.
    """

    def __init__(self, config: ControllerConfig) -> None:
        self._config = config
        self._attitude: Array | None = None
        self._tipping_since: float | None = None
        self._resting_until = -np.inf
        self.catches = 0

    def reset(self) -> None:
        self._attitude = None
        self._tipping_since = None
        self._resting_until = -np.inf
        self.catches = 0

    def update(
        self,
        t: float,
        dt: float,
        attitude: Array,
        commanded_tilt: Array,
        legs: Legs,
        com: Array,
        gravity: Array,
    ) -> list[int]:
        """The swinging legs to lower now. ``attitude`` is (roll, pitch) [rad];
        ``commanded_tilt`` the posture step of last tick."""
        cfg = self._config
        previous, self._attitude = self._attitude, attitude
        if not legs.swings or previous is None or dt <= 0.0 or t < self._resting_until:
            self._tipping_since = None
            return []
        # Tilting that the posture balance did not command: the feet rotated by (droll,
        # dpitch) in the body frame turn the body by about minus that.
        unexpected = (attitude - previous) + commanded_tilt
        tilting = float(np.max(np.abs(unexpected))) > cfg.tip_rate * dt
        if not tilting or self._sensed_support_holds(legs, com, gravity):
            self._tipping_since = None
            return []
        if self._tipping_since is None:
            self._tipping_since = t
        if t - self._tipping_since < cfg.catch_time:
            return []
        self._tipping_since = None
        lowered = [
            leg for leg, swing in legs.swings.items()
            if swing.catches < cfg.catch_budget
            and (swing.phase is not SwingPhase.LOWER or len(swing.candidates) != 1)
        ]
        if lowered:
            self.catches += 1
            self._resting_until = t + cfg.catch_refractory_time
        return lowered

    @staticmethod
    def _sensed_support_holds(legs: Legs, com: Array, gravity: Array) -> bool:
        if legs.sensed.sum() < MIN_SUPPORT:
            return False
        return static_margin(com, legs.feet[legs.sensed], gravity) >= 0.0
