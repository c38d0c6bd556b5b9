"""Righting: a body tipped far from level is levelled before the robot walks on.

When a foot slides into a hole under a tripod, the body can come to rest tilted on a rim:
the feet on the raised side hang in the air, and the legs on the low side cannot climb out,
since the tilt puts the top of their workspaces below the rim. Walking on from there does
not help: every lift is judged on two or three sensed feet, and every body move fits the
posture to feet that do not bear. So once the IMU has sensed a tilt beyond ``enter_tilt``
for ``delay`` while a supporting foot senses no ground (on a slope every supporting foot
does, and the body rightly leans with it), the controller stops lifting legs and making
progress, and levels the body about its feet (the supporting feet that hang reach down to
the ground); it walks on once the tilt is below ``exit_tilt``, or after ``limit`` if the
body cannot be levelled, and then waits ``limit`` again before it may right the body anew
(docs/controller.md, "Righting").
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: Supporting feet that hang may reach this far [m] below their workspace's bottom while
#: the body is being levelled (the legs reach farther than the workspace cylinder).
REACH_BELOW_M = 0.04


def tilt_of(gravity_in_body: Array) -> float:
    """Angle [rad] between the body's z axis and the vertical, from gravity in the body
    frame."""
    g = np.asarray(gravity_in_body, dtype=float)
    norm = float(np.linalg.norm(g))
    if norm == 0.0:
        return 0.0
    return math.acos(min(1.0, max(-1.0, -float(g[2]) / norm)))


def levelling_rotation(gravity_in_body: Array, largest: float) -> Array:
    """Rotation (3, 3) of body-frame points, by at most ``largest`` [rad], that turns the
    body toward level: gravity in the body frame toward ``-z`` (world-fixed points, such
    as the supporting feet, turn with it)."""
    g = np.asarray(gravity_in_body, dtype=float)
    g = g / np.linalg.norm(g)
    down = np.array([0.0, 0.0, -1.0])
    axis = np.cross(g, down)
    s = float(np.linalg.norm(axis))
    if s < 1e-12:
        return np.eye(3)
    angle = min(math.atan2(s, float(g @ down)), largest)
    k = axis / s
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    rot: Array = np.eye(3) + math.sin(angle) * kx + (1.0 - math.cos(angle)) * (kx @ kx)
    return rot


class Righting:
    """Whether the body is being levelled, from the sensed tilt.

    Args:
        enter_tilt: tilt [rad] beyond which righting starts once it has lasted ``delay``
            (0: never).
        exit_tilt: tilt [rad] below which righting ends.
        delay: time [s] the tilt must stay beyond ``enter_tilt`` with a foot unfelt.
        limit: longest time [s] of one righting, and the wait after one that gave up.

    Attributes:
        active: the body is being levelled.
        count: times righting started since reset.
    """

    def __init__(self, enter_tilt: float, exit_tilt: float, delay: float, limit: float) -> None:
        self._enter = enter_tilt
        self._exit = exit_tilt
        self._delay = delay
        self._limit = limit
        self.reset()

    @property
    def enabled(self) -> bool:
        return self._enter > 0.0

    def reset(self) -> None:
        self._over = self._age = self._rest = 0.0  # [s]
        self.active = False
        self.count = 0

    def update(self, dt: float, tilt: float, unfelt: bool) -> bool:
        """Advance by ``dt`` [s] with the sensed ``tilt`` [rad] and whether a supporting
        foot senses no ground (``unfelt``); return :attr:`active`."""
        if not self.enabled:
            return False
        if self.active:
            self._age += dt
            if tilt < self._exit or self._age >= self._limit:
                self.active = False
                self._over = 0.0
                self._rest = self._limit if tilt >= self._exit else 0.0
            return self.active
        if self._rest > 0.0:
            self._rest = max(0.0, self._rest - dt)
            return False
        self._over = self._over + dt if tilt > self._enter and unfelt else 0.0
        if self._over >= self._delay:
            self.active = True
            self._age = 0.0
            self.count += 1
        return self.active
