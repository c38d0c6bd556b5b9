"""Ring order from geometry: legs around the body by the angle of their mounts.

The controller's neighbours and the periodic gaits' tripods follow the order of the legs,
so it must go around the body. Legs are sorted counter-clockwise (seen from above) by the
angle of their mount about the mounts' centroid, starting from the leg listed first. A
list that already goes around the body, either way and starting anywhere, is kept as it
is. Two mounts at nearly the same angle make the ring ambiguous and are refused.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from freegait.errors import RobotModelError

#: Mounts closer than this [rad] in angle about the centroid make the ring ambiguous.
AMBIGUOUS_ANGLE = math.radians(2.0)


def ring_order(names: Sequence[str], mounts: np.ndarray) -> list[int]:
    """Indices of ``names`` in ring order (module docstring); ``mounts`` (n, 3) [m]."""
    xy = np.asarray(mounts, dtype=float)[:, :2]
    centred = xy - xy.mean(axis=0)
    angle = np.arctan2(centred[:, 1], centred[:, 0])
    n = len(names)
    if np.any(np.hypot(centred[:, 0], centred[:, 1]) < 1e-6):
        i = int(np.argmin(np.hypot(centred[:, 0], centred[:, 1])))
        raise RobotModelError(f"legs.{names[i]}", "mount at the centre of the ring; the "
                              "order of legs around the body is ambiguous")
    order = sorted(range(n), key=lambda i: (angle[i] - angle[0]) % (2 * math.pi))
    for a, b in zip(order, order[1:] + order[:1], strict=True):
        gap = (angle[b] - angle[a]) % (2 * math.pi)
        if gap < AMBIGUOUS_ANGLE and a != b:
            raise RobotModelError(
                f"legs.{names[b]}",
                f"mount at the same angle about the body centre as leg {names[a]} "
                f"({math.degrees(angle[a]):.1f} deg); the order of legs around the body "
                "is ambiguous")
    position = {leg: k for k, leg in enumerate(order)}
    steps = {(position[(i + 1) % n] - position[i]) % n for i in range(n)}
    if steps in ({1}, {n - 1}):
        return list(range(n))  # already a ring, either way round
    return order


def reorder_note(source: str, names: Sequence[str], order: list[int]) -> str:
    """The one-line note saying a robot's legs were reordered (empty when not)."""
    if order == list(range(len(names))):
        return ""
    return (f"{source}: legs {' '.join(names)} are not in ring order; using "
            f"{' '.join(names[i] for i in order)} (around the body by their mounts)")
