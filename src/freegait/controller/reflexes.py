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


class LostFootholdReflex:
    """A supporting leg whose contact has been off for ``contact_loss_time`` steps again.

    Short dropouts of the sensor are ignored. The leg re-steps (counted as a retry) when its
    ring neighbours are supporting and more than three feet support.

    Attributes:
        resteps: re-steps since reset.
    """

    def __init__(self, config: ControllerConfig, neighbours: NDArray[np.int64]) -> None:
        self._config = config
        self._neighbours = neighbours
        self._lost_since: list[float | None] = [None] * len(neighbours)
        self.resteps = 0

    def reset(self) -> None:
        self._lost_since = [None] * len(self._neighbours)
        self.resteps = 0

    def update(
        self, t: float, legs: Legs, contact: NDArray[np.bool_], lift: Callable[[int], None]
    ) -> None:
        """Re-step lost footholds through ``lift``; then judge ``legs.sensed``/``bearing``."""
        n = legs.n
        for leg in range(n):
            if not legs.stance[leg] or contact[leg]:
                self._lost_since[leg] = None
            elif self._lost_since[leg] is None:
                self._lost_since[leg] = t
        for leg in range(n):
            since = self._lost_since[leg]
            if since is None or t - since < self._config.contact_loss_time:
                continue
            if legs.stance[self._neighbours[leg]].all() and legs.stance.sum() > MIN_SUPPORT:
                lift(leg)
                self.resteps += 1
                self._lost_since[leg] = None
        legs.sensed = legs.stance & contact
        legs.bearing = legs.sensed if legs.sensed.sum() >= MIN_SUPPORT else legs.stance.copy()


class CatchReflex:
    """Put swinging feet straight down when the sensed support no longer holds the body.

    A foot that landed on the rim of a hole can slide in once it is loaded. When the body
    tilts faster than ``tip_rate`` beyond what the posture balance commanded, while the feet
    that sense contact leave the centre of mass outside their polygon, for ``catch_time``,
    every swinging foot still in the air is lowered where it is, to catch the robot; it then
    steps on from there as usual.

    Attributes:
        catches: times the reflex fired since reset.
    """

    def __init__(self, config: ControllerConfig) -> None:
        self._config = config
        self._attitude: Array | None = None
        self._tipping_since: float | None = None
        self.catches = 0

    def reset(self) -> None:
        self._attitude = None
        self._tipping_since = None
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
    ) -> None:
        """``attitude`` is (roll, pitch) [rad]; ``commanded_tilt`` the posture step of last tick."""
        previous, self._attitude = self._attitude, attitude
        if not legs.swings or previous is None or dt <= 0.0:
            self._tipping_since = None
            return
        # Tilting that the posture balance did not command: the feet rotated by (droll,
        # dpitch) in the body frame turn the body by about minus that.
        unexpected = (attitude - previous) + commanded_tilt
        tilting = float(np.max(np.abs(unexpected))) > self._config.tip_rate * dt
        margin = static_margin(com, legs.feet[legs.sensed], gravity)
        if margin >= 0.0 or not tilting:
            self._tipping_since = None
            return
        if self._tipping_since is None:
            self._tipping_since = t
        if t - self._tipping_since < self._config.catch_time:
            return
        for swing in legs.swings.values():
            if swing.phase is not SwingPhase.LOWER or len(swing.candidates) != 1:
                swing.candidates = np.array([[swing.foot[0], swing.foot[1], swing.liftoff[2]]])
                swing.retrying = True
                swing.set_phase(SwingPhase.LOWER)
        self.catches += 1
        self._tipping_since = None
