"""The legs as the controller believes them: where each foot is, which support, which swing.

One :class:`Legs` object is shared by the controller's roles. Feet are in the body frame:
supporting feet move with every body step (they are fixed on the ground), swinging feet are
the swing's commanded positions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from freegait.controller.swing import Swing

Array = NDArray[np.float64]


@dataclass
class Legs:
    """Per-leg state of one tick.

    Attributes:
        feet: (n, 3) foot positions [m] in the body frame.
        stance: (n,) legs supporting (feet fixed on the ground).
        swings: the swings in progress, by leg index.
        sensed: (n,) supporting legs whose feet sense contact now.
        bearing: (n,) supporting legs trusted to bear: ``sensed`` when at least three feet
            sense contact, else every supporting leg (a foot whose sensor is off may still
            bear, and fewer than three sensed feet cannot hold the robot).
    """

    feet: Array
    stance: NDArray[np.bool_] = field(init=False)
    swings: dict[int, Swing] = field(init=False)
    sensed: NDArray[np.bool_] = field(init=False)
    bearing: NDArray[np.bool_] = field(init=False)

    def __post_init__(self) -> None:
        n = len(self.feet)
        self.stance = np.ones(n, dtype=bool)
        self.swings = {}
        self.sensed = np.ones(n, dtype=bool)
        self.bearing = np.ones(n, dtype=bool)

    @property
    def n(self) -> int:
        return len(self.feet)

    def phases(self) -> tuple[str, ...]:
        """Per leg ``"support"`` or the swing phase (``"lift"``, ``"transfer"``, ``"lower"``)."""
        return tuple(
            self.swings[i].phase.value if i in self.swings else "support" for i in range(self.n)
        )
