"""Terrains with holes on a square lattice: forbidden cells and stepping stones.

Both tile a random patch of about ``period`` metres (rounded to a whole number of cells or
stones) over the whole plane. The surface under and between the holes comes from a
``base`` terrain ("flat", "rough", a :class:`Terrain`, or a mapping with a ``kind``; a
rough base without its own ``seed`` takes the holes' seed).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from freegait.errors import ConfigError
from freegait.terrain._checks import check_int, check_real, table_side
from freegait.terrain.base import Terrain, terrain_from_params
from freegait.terrain.fields import flat, rough

BASE_KINDS = ("flat", "rough")

#: Queries of at most this many points (a robot's feet) take the plain-float path.
SMALL_QUERY = 16


def _resolve_base(base: object, seed: int, start_clear_radius: float) -> Terrain:
    """Turn a ``base`` parameter into a Terrain; a named random base reuses ``seed``."""
    if isinstance(base, Terrain):
        return base
    if base == "flat":
        return flat(start_clear_radius=start_clear_radius)
    if base == "rough":
        return rough(seed=seed, start_clear_radius=start_clear_radius)
    if isinstance(base, Mapping) and "kind" in base:
        params = {k: v for k, v in base.items() if k != "kind"}
        if base["kind"] == "rough":
            # Without its own seed, a random base follows the holes' seed, so a sweep over
            # terrain seeds varies both.
            params.setdefault("seed", seed)
        return terrain_from_params(base["kind"], params)
    raise ConfigError(
        "terrain.base",
        f"unknown base {base!r}; allowed: {', '.join(BASE_KINDS)}, a Terrain, "
        "or a mapping with a 'kind' key",
    )


@dataclass(frozen=True, kw_only=True)
class _LatticeTerrain(Terrain):
    """Common parts: seed, period, base surface, and the periodic start-clear disc."""

    has_holes = True
    seed: int = 0
    period: float = 20.0
    base: Any = "flat"
    _tile: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        self._set("seed", check_int("seed", self.seed))
        self._set("period", check_real("period", self.period, lo=0.0, lo_open=True))
        self._set("base", _resolve_base(self.base, self.seed, self.start_clear_radius))

    def _surface(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return self.base._surface(x, y)


@dataclass(frozen=True, kw_only=True)
class ForbiddenCellsTerrain(_LatticeTerrain):
    """Square cells of side ``cell`` [m], a corner at the origin, axis-aligned; each is a
    hole iff its uniform draw ``u < density``. Cells that intersect the start-clear disc
    (around the origin of every tile copy) are solid."""

    kind = "forbidden_cells"
    cell: float = 0.04
    density: float = 0.3
    _hole: np.ndarray = field(init=False, repr=False, compare=False)
    _n: int = field(init=False, repr=False, compare=False)
    _inv_cell: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        c = check_real("cell", self.cell, lo=0.0, lo_open=True)
        d = check_real("density", self.density, lo=0.0, hi=1.0, hi_open=True)
        self._set_all(cell=c, density=d)
        n = table_side("cell", self.period, c)
        tile = n * c
        rng = np.random.default_rng(self.seed)
        hole = rng.random((n, n)) < d
        # Distance from cell [i c, (i+1) c] to the nearest image of 0 is min(i c, tile - (i+1) c).
        lo = np.arange(n) * c
        dist = np.minimum(lo, tile - (lo + c))
        clear = dist[None, :] ** 2 + dist[:, None] ** 2 < self.start_clear_radius**2
        hole &= ~clear
        hole.setflags(write=False)
        self._set("_hole", hole)
        self._set("_n", n)
        self._set("_tile", tile)
        self._set("_inv_cell", 1.0 / c)

    def _solid_few(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The cell lookup on plain floats (the same cells as the array path)."""
        inv, n, hole = self._inv_cell, self._n, self._hole
        try:
            flags = [not hole[math.floor(b * inv) % n, math.floor(a * inv) % n]
                     for a, b in zip(x.ravel().tolist(), y.ravel().tolist(), strict=True)]
        except (ValueError, OverflowError):  # NaN or inf: the array path's answer
            i = np.floor(x * inv).astype(np.intp) % n
            j = np.floor(y * inv).astype(np.intp) % n
            return ~hole[j, i]
        return np.array(flags, dtype=bool).reshape(x.shape)

    @property
    def holes(self) -> np.ndarray:
        """Hole table, ``holes[j, i]`` for cell ``[i c, (i+1) c) x [j c, (j+1) c)`` (read-only)."""
        return self._hole

    @property
    def tile(self) -> float:
        """Actual period [m] of the pattern: a whole number of cells near ``period``."""
        return self._tile

    def _solid(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        if x.size <= SMALL_QUERY:
            ok = self._solid_few(x, y)
        else:
            i = np.floor(x * self._inv_cell).astype(np.intp) % self._n
            j = np.floor(y * self._inv_cell).astype(np.intp) % self._n
            ok = ~self._hole[j, i]
        if self.base.has_holes:
            ok &= self.base._solid(x, y)
        return ok


@dataclass(frozen=True, kw_only=True)
class SteppingStonesTerrain(_LatticeTerrain):
    """Square stones of side ``stone`` [m], nominally centred on ``(i p, j p)`` with pitch
    ``p = stone + gap`` (one stone centred on the origin); every stone centre is shifted by a
    uniform offset in ``[-jitter, jitter]`` per axis (``jitter <= gap / 2`` so stones never
    overlap and stone ``(i, j)`` stays inside the cell ``|x - i p| <= p / 2``); each stone is
    removed with probability ``missing``. Everything off the stones is a hole, except the
    start-clear disc (around the origin of every tile copy)."""

    kind = "stepping_stones"
    stone: float = 0.08
    gap: float = 0.04
    jitter: float = 0.0
    missing: float = 0.0
    _offset: np.ndarray = field(init=False, repr=False, compare=False)
    _present: np.ndarray = field(init=False, repr=False, compare=False)
    _n: int = field(init=False, repr=False, compare=False)
    _pitch: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        s = check_real("stone", self.stone, lo=0.0, lo_open=True)
        g = check_real("gap", self.gap, lo=0.0)
        jit = check_real("jitter", self.jitter, lo=0.0, hi=g / 2.0)
        miss = check_real("missing", self.missing, lo=0.0, hi=1.0, hi_open=True)
        self._set_all(stone=s, gap=g, jitter=jit, missing=miss)
        p = s + g
        n = table_side("stone", self.period, p)
        rng = np.random.default_rng(self.seed)
        # Always draw offsets then presence, so `missing` draws do not depend on `jitter`.
        offset = rng.uniform(-jit, jit, size=(2, n, n))
        present = rng.random((n, n)) >= miss
        offset.setflags(write=False)
        present.setflags(write=False)
        self._set("_offset", offset)
        self._set("_present", present)
        self._set("_n", n)
        self._set("_pitch", p)
        self._set("_tile", n * p)

    @property
    def tile(self) -> float:
        """Actual period [m] of the pattern: a whole number of pitches near ``period``."""
        return self._tile

    @property
    def pitch(self) -> float:
        """Stone pitch ``stone + gap`` [m]."""
        return self._pitch

    def stone_centres(
        self, i: np.ndarray | int, j: np.ndarray | int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Centre ``(x, y)`` [m] of stone ``(i, j)`` and whether it is present (not missing)."""
        i, j = np.broadcast_arrays(np.asarray(i, dtype=np.intp), np.asarray(j, dtype=np.intp))
        ic, jc = i % self._n, j % self._n
        cx = i * self._pitch + self._offset[0, jc, ic]
        cy = j * self._pitch + self._offset[1, jc, ic]
        return cx, cy, self._present[jc, ic]

    def _solid(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        p, n, half = self._pitch, self._n, 0.5 * self.stone
        # The only stone that can contain (x, y) is the one of the nearest lattice node.
        i = np.floor(x / p + 0.5).astype(np.intp)
        j = np.floor(y / p + 0.5).astype(np.intp)
        ic, jc = i % n, j % n
        ok = (
            (np.abs(x - i * p - self._offset[0, jc, ic]) <= half)
            & (np.abs(y - j * p - self._offset[1, jc, ic]) <= half)
            & self._present[jc, ic]
        )
        r = self.start_clear_radius
        if r > 0.0:
            t = self._tile
            xw = x - t * np.floor(x / t + 0.5)
            yw = y - t * np.floor(y / t + 0.5)
            ok |= xw * xw + yw * yw <= r * r
        if self.base.has_holes:
            ok &= self.base._solid(x, y)
        return ok


# The kinds by their scenario names: keyword parameters only, defaults from the dataclasses.
forbidden_cells = ForbiddenCellsTerrain.from_params
stepping_stones = SteppingStonesTerrain.from_params
