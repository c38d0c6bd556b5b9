"""A fall that lasts until the robot has been up for a while.

MuJoCo's fall test (body on the ground, tilted, collapsed) flickers while a fallen body
rocks on the ground, and every flicker would otherwise count as a new fall. The latch holds
a fall until the test has been false for ``clear_time`` [s] in a row.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from freegait import validation as v


@dataclass
class FallLatch:
    """Attributes:
        clear_time: time [s] the fall test must stay false for a fall to end.
    """

    clear_time: float = 0.5
    down: bool = field(default=False, init=False)
    _clear_for: float = field(default=0.0, init=False, repr=False)

    def __post_init__(self) -> None:
        v.real(self.clear_time, "clear_time", lo=0, unit="s")

    def update(self, falling: bool, dt: float) -> bool:
        """Feed one tick's fall test after ``dt`` [s]; returns whether the robot is down."""
        if falling:
            self.down, self._clear_for = True, 0.0
        elif self.down:
            self._clear_for += dt
            if self._clear_for >= self.clear_time - 1e-12:
                self.down, self._clear_for = False, 0.0
        return self.down
