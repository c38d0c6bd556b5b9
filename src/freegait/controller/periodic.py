"""Classic fixed-phase gaits (tripod, ripple, wave) as baselines for the free gait.

A periodic gait lifts each leg at a fixed phase of a cycle of period
``swing_time / (1 - duty_factor)``; everything else (AEPs, foothold search, swing, balance,
stability checks) is the free-gait controller's, so that only the gait pattern differs.
Sides are read from the ring order: the first half of the ring is the left side from front
to back, the second half the right side from back to front (as ``ring_robot`` builds it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from freegait.errors import ConfigError

Array = NDArray[np.float64]

GAITS = ("free", "tripod", "ripple", "wave")


def _side_positions(n: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Per ring index: side (0 left, 1 right) and position from the front (0 = front)."""
    k = n // 2
    idx = np.arange(n)
    side = (idx >= k).astype(np.int64)
    position = np.where(idx < k, idx, n - 1 - idx)
    return side, position


@dataclass(frozen=True)
class PeriodicGait:
    """Phase offsets (in cycles) at which each leg lifts, and the duty factor.

    Attributes:
        name: ``"tripod"``, ``"ripple"`` or ``"wave"``.
        offsets: (n,) lift phase of each leg in [0, 1).
        duty_factor: fraction of the cycle each leg spends in support.
    """

    name: str
    offsets: Array
    duty_factor: float

    @classmethod
    def build(cls, name: str, n_legs: int, duty_factor: float | None = None) -> PeriodicGait:
        """The named gait for ``n_legs`` legs in a ring (``duty_factor`` only for wave)."""
        side, position = _side_positions(n_legs)
        k = n_legs // 2
        back_to_front = (k - 1 - position).astype(float)  # 0 for the rear leg
        if name == "tripod":
            if n_legs < 6:
                raise ConfigError("controller.gait", "tripod needs six or more legs")
            offsets = 0.5 * (np.arange(n_legs) % 2)
            beta = 0.5
        elif name == "ripple":
            if n_legs < 6:
                raise ConfigError("controller.gait", "ripple needs six or more legs")
            # Each side a back-to-front wave; the right side half a cycle behind the left.
            offsets = (back_to_front / k + 0.5 * side) % 1.0
            beta = 1.0 - 1.0 / k
        elif name == "wave":
            # One leg at a time: the left side back to front, then the right side.
            offsets = (back_to_front + k * side) / n_legs
            beta = 1.0 - 1.0 / n_legs if duty_factor is None else duty_factor
        else:
            raise ConfigError(
                "controller.gait", f"unknown gait {name!r}; allowed: {', '.join(GAITS)}"
            )
        return cls(name=name, offsets=np.asarray(offsets, dtype=float), duty_factor=beta)

    def cycle_time(self, swing_time: float) -> float:
        """Cycle period [s]: a swing takes the non-support share of it."""
        return swing_time / (1.0 - self.duty_factor)

    def first_lifts(self, t: float, swing_time: float) -> Array:
        """Each leg's first scheduled lift time [s] at or after ``t``."""
        period = self.cycle_time(swing_time)
        return self.next_lifts(self.offsets * period - 1e-9, t, period)

    @staticmethod
    def next_lifts(previous: Array, t: float, period: float) -> Array:
        """The scheduled lift times after ``t`` on each leg's grid ``previous + k period``."""
        cycles = np.maximum(np.ceil((t - previous) / period), 0.0)
        return previous + cycles * period


def validate_gait(gait: str, duty_factor: float | None) -> None:
    """Check the gait fields of a controller configuration."""
    if gait not in GAITS:
        raise ConfigError("controller.gait", f"must be one of {', '.join(GAITS)}, got {gait!r}")
    if duty_factor is None:
        return
    if gait != "wave":
        raise ConfigError("controller.duty_factor", 'applies only to gait = "wave"')
    if (
        isinstance(duty_factor, bool)
        or not isinstance(duty_factor, (int, float))
        or not math.isfinite(duty_factor)
        or not 0.5 <= duty_factor < 1.0
    ):
        raise ConfigError("controller.duty_factor", f"must be in [0.5, 1), got {duty_factor!r}")
