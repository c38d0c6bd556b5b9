"""Classic fixed-phase gaits (tripod, ripple, wave) as baselines for the free gait.

A periodic gait lifts each leg at a fixed phase of a cycle of period
``t_s / (1 - duty_factor)``, ``t_s`` the swing's duration (``SwingLimits.duration``: the
swing time and the soft touch-down); everything else (AEPs, foothold search, swing, balance)
is the free-gait controller's, so that only the gait pattern differs. Sides are read from
the ring order: the first half of the ring is the left side from front to back, the second
half the right side from back to front (as ``ring_robot`` builds it). Phase tables, their
sources and the wave gait's stability margin are in docs/controller.md.

Every pattern is a member of the wave family (McGhee and Frank 1968; Song and Waldron 1989):
on each side a leg lifts as the leg behind it touches down, so lifts run from back to front
one ``1 - beta`` of a cycle apart, and the right side is half a cycle behind the left. The
tripod is its ``beta = 1/2`` member on six legs, the ripple its ``beta = 1 - 1/k`` member
(``k`` legs a side: one leg of each side swinging at a time).

The ``*_adaptive`` names keep the pattern but hold its clock until the legs that the pattern
has on the ground at a lift have touched down (see ``periodic_rule.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from freegait import validation
from freegait.errors import ConfigError

Array = NDArray[np.float64]

#: The fixed patterns, and the suffix of their adaptive variants.
PATTERNS = ("tripod", "ripple", "wave")
ADAPTIVE_SUFFIX = "_adaptive"
GAITS = ("free", *PATTERNS, *(p + ADAPTIVE_SUFFIX for p in PATTERNS))
#: Gaits whose duty factor may be chosen.
DUTY_GAITS = ("wave", "wave" + ADAPTIVE_SUFFIX)
#: The wave gait's duty factor range, every leg count: beta >= 3/4 keeps its stroke term
#: R (4 beta - 3) / (4 beta) of the longitudinal margin >= 0 (docs/controller.md).
WAVE_MIN_DUTY = 0.75
#: Default wave duty factor: one leg at a time (1 - 1/n), and at least 5/6 so that a
#: quadruped's wave keeps a margin (a tenth of its stroke).
WAVE_DEFAULT_MIN_DUTY = 5.0 / 6.0


def side_positions(n: int) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Per ring index: side (0 left, 1 right) and position from the front (0 = front)."""
    k = n // 2
    idx = np.arange(n)
    side = (idx >= k).astype(np.int64)
    position = np.where(idx < k, idx, n - 1 - idx)
    return side, position


def wave_offsets(n_legs: int, duty_factor: float) -> Array:
    """Lift phases (n,) in cycles of the wave family with duty factor ``beta``.

    On each side the leg ``b`` places from the rear lifts ``b (1 - beta)`` of a cycle after
    the rear leg (it lifts as the leg behind it lands); the right side is half a cycle
    behind the left. The left rear leg lifts at phase 0.
    """
    side, position = side_positions(n_legs)
    from_rear = (n_legs // 2 - 1 - position).astype(float)
    offsets: Array = (-from_rear * duty_factor + 0.5 * side) % 1.0
    return offsets


def base_pattern(gait: str) -> tuple[str, bool]:
    """The fixed pattern of a gait name and whether it is the adaptive variant."""
    if gait.endswith(ADAPTIVE_SUFFIX):
        return gait.removesuffix(ADAPTIVE_SUFFIX), True
    return gait, False


def default_wave_duty(n_legs: int) -> float:
    """The wave gait's duty factor when none is given: ``max(1 - 1/n, 5/6)``."""
    return max(1.0 - 1.0 / n_legs, WAVE_DEFAULT_MIN_DUTY)


@dataclass(frozen=True)
class PeriodicGait:
    """Phase offsets (in cycles) at which each leg lifts, and the duty factor.

    Attributes:
        name: the pattern, ``"tripod"``, ``"ripple"`` or ``"wave"``.
        offsets: (n,) lift phase of each leg in [0, 1).
        duty_factor: fraction of the cycle each leg spends in support.
        adaptive: hold the cycle until the legs due on the ground have touched down.
    """

    name: str
    offsets: Array
    duty_factor: float
    adaptive: bool = False

    @classmethod
    def build(cls, gait: str, n_legs: int, duty_factor: float | None = None) -> PeriodicGait:
        """The named gait for ``n_legs`` legs in a ring (``duty_factor`` only for wave)."""
        name, adaptive = base_pattern(gait)
        k = n_legs // 2
        if name in ("tripod", "ripple"):
            if n_legs < 6:
                raise ConfigError("controller.gait", f"{gait} needs six or more legs")
            if name == "tripod":
                # Alternate legs of the ring (on six legs the wave family's beta = 1/2).
                offsets = 0.5 * (np.arange(n_legs) % 2)
                beta = 0.5
            else:
                beta = 1.0 - 1.0 / k
                offsets = wave_offsets(n_legs, beta)
        elif name == "wave":
            beta = default_wave_duty(n_legs) if duty_factor is None else duty_factor
            offsets = wave_offsets(n_legs, beta)
        else:
            raise ConfigError(
                "controller.gait", f"unknown gait {gait!r}; allowed: {', '.join(GAITS)}"
            )
        return cls(
            name=name, offsets=np.asarray(offsets, dtype=float), duty_factor=beta,
            adaptive=adaptive,
        )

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

    def down_at_lift(self) -> NDArray[np.bool_]:
        """(n, n): ``[i, j]`` when the pattern has leg ``j`` on the ground as ``i`` lifts.

        Leg ``j`` is on the ground just after phase ``o_i`` unless its swing, which spans
        ``[o_j, o_j + 1 - beta)``, covers that instant; a leg never counts itself.
        """
        swing = 1.0 - self.duty_factor
        since = (self.offsets[:, None] - self.offsets[None, :]) % 1.0
        # Equal phases (a group lifting together) are one swing, not a finished cycle.
        since = np.where(np.isclose(since, 1.0) | np.isclose(since, 0.0), 0.0, since)
        down = since >= swing - 1e-9
        np.fill_diagonal(down, False)
        return down


def validate_gait(gait: str, duty_factor: float | None) -> None:
    """Check the gait fields of a controller configuration."""
    validation.choice(gait, "controller.gait", GAITS)
    if duty_factor is None:
        return
    if gait not in DUTY_GAITS:
        raise ConfigError(
            "controller.duty_factor", f"applies only to gait = {' or '.join(DUTY_GAITS)}"
        )
    validation.real(duty_factor, "controller.duty_factor", lo=WAVE_MIN_DUTY, hi=1.0,
                    hi_open=True)
