"""Upper bounds of the ground from a compiled MuJoCo model's heightfield.

The MuJoCo simulator's fall tests compare the body's height with the ground under it; asking
the terrain costs a surface evaluation per tick, but a bound read from the heightfield that
MuJoCo already holds says at once, nearly always, that the body is far above any ground.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

#: Allowance [m] above the heightfield's samples for the ground between them (interpolation
#: overshoot, a slope rising past a sample: 1 cm samples of a 60 degree slope differ by 1.7 cm).
CEILING_ALLOWANCE = 0.02
#: Side [m] of the blocks over which :class:`GroundCeiling` takes the highest sample.
CEILING_BLOCK = 0.1


class GroundCeiling:
    """Upper bounds [m] of the ground near any point, from the model's heightfield.

    The samples are max-pooled over blocks of :data:`CEILING_BLOCK`, then over the blocks
    within ``reach`` [m] of each block, plus :data:`CEILING_ALLOWANCE`: ``at(x, y)`` bounds
    the ground within ``reach`` of ``(x, y)``, so the fall tests ask the terrain (or scan
    the contacts) only when the body is actually low.
    """

    def __init__(self, model: mujoco.MjModel, terrain_geom: int, reach: float) -> None:
        hid = int(model.geom_dataid[terrain_geom])
        nrow, ncol = int(model.hfield_nrow[hid]), int(model.hfield_ncol[hid])
        sx, sy, elevation, _ = (float(v) for v in model.hfield_size[hid])
        gx, gy, gz = (float(v) for v in model.geom_pos[terrain_geom])
        adr = int(model.hfield_adr[hid])
        heights = gz + elevation * model.hfield_data[adr:adr + nrow * ncol].reshape(nrow, ncol)
        res = 2.0 * sx / max(ncol - 1, 1)
        k = max(1, round(CEILING_BLOCK / res))
        rows, cols = -(-nrow // k), -(-ncol // k)
        padded = np.full((rows * k, cols * k), -np.inf)
        padded[:nrow, :ncol] = heights
        blocks = padded.reshape(rows, k, cols, k).max(axis=(1, 3))
        spread = math.ceil(reach / (k * res)) + 1
        wide = np.pad(blocks, spread, constant_values=-np.inf)
        top = np.full_like(blocks, -np.inf)
        for dj in range(2 * spread + 1):
            for di in range(2 * spread + 1):
                top = np.maximum(top, wide[dj:dj + rows, di:di + cols])
        self._top = (top + CEILING_ALLOWANCE).tolist()
        self._x0, self._y0 = gx - sx, gy - sy
        self._inv = 1.0 / (k * res)
        self._rows, self._cols = rows, cols

    def at(self, x: float, y: float) -> float:
        """An upper bound [m] of the ground within ``reach`` of ``(x, y)`` (+inf off the field)."""
        i = math.floor((x - self._x0) * self._inv)
        j = math.floor((y - self._y0) * self._inv)
        if 0 <= i < self._cols and 0 <= j < self._rows:
            return float(self._top[j][i])
        return math.inf


__all__ = ["CEILING_ALLOWANCE", "CEILING_BLOCK", "GroundCeiling"]
