"""Foot workspaces: vertical cylinders around each reference position, in the body frame.

The shape is a cylinder of radius ``radius`` [m] about the vertical through the reference
foot position, from ``z_below`` under the reference to ``z_above`` over it. A cylinder is the
shape the paper's arcs are fitted to (a foot's stroke is a chord of its circle), and it is
checked at model construction to lie inside what the leg's inverse kinematics can reach.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class CylinderWorkspaces:
    """The workspaces of all legs, vectorised.

    Attributes:
        centre: (n, 3) reference positions [m] in the body frame.
        radius: (n,) horizontal radius [m].
        z_below: (n,) depth [m] the foot may reach under its reference height.
        z_above: (n,) height [m] the foot may rise over its reference height.
    """

    centre: Array
    radius: Array
    z_below: Array
    z_above: Array

    def horizontal_excess(self, feet_in_body: ArrayLike) -> Array:
        """Horizontal distance [m] beyond the cylinder wall (negative inside), per leg."""
        p = np.asarray(feet_in_body, dtype=float)
        d = np.hypot(p[..., 0] - self.centre[:, 0], p[..., 1] - self.centre[:, 1])
        out: Array = d - self.radius
        return out

    def excess(self, feet_in_body: ArrayLike) -> Array:
        """Largest violation [m] of any face of the cylinder (negative inside), per leg."""
        p = np.asarray(feet_in_body, dtype=float)
        dz = p[..., 2] - self.centre[:, 2]
        return np.asarray(np.maximum.reduce(
            [self.horizontal_excess(p), dz - self.z_above, -self.z_below - dz])
        )

    def contains(self, feet_in_body: ArrayLike, tol: float = 1e-9) -> NDArray[np.bool_]:
        """Whether each foot lies inside its workspace (with tolerance ``tol`` [m])."""
        return self.excess(feet_in_body) <= tol

    def boundary_samples(self, leg: int, n_around: int = 24, n_up: int = 5) -> Array:
        """Points on the surface of one leg's cylinder, for reachability checks: (m, 3)."""
        angles = np.linspace(0.0, 2.0 * np.pi, n_around, endpoint=False)
        c = self.centre[leg]
        heights = np.linspace(-self.z_below[leg], self.z_above[leg], n_up)
        pts = []
        for h in heights:
            for rad in (self.radius[leg], 0.5 * self.radius[leg], 0.0):
                pts.append(
                    np.stack(
                        [c[0] + rad * np.cos(angles), c[1] + rad * np.sin(angles),
                         np.full_like(angles, c[2] + h)],
                        axis=1,
                    )
                )
        return np.concatenate(pts)
