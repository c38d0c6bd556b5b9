"""Hole-free terrains given by a height function: flat, rough, steps and slope."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from freegait.errors import ConfigError
from freegait.terrain._checks import MAX_TABLE_SIDE, check_int, check_real
from freegait.terrain.base import Terrain

# Catmull-Rom basis: weights of nodes (-1, 0, 1, 2) are (1, t, t^2, t^3) @ _CR.
_CR = 0.5 * np.array(
    [[0.0, 2.0, 0.0, 0.0], [-1.0, 0.0, 1.0, 0.0], [2.0, -5.0, 4.0, -1.0], [-1.0, 3.0, -3.0, 1.0]]
)
_CR_OFFSETS = np.arange(-1, 3)
_POWERS = np.arange(4)

#: Grid nodes per wavelength of the rough field (spacing <= wavelength / 10).
ROUGH_NODES_PER_WAVELENGTH = 10


def _unit(direction: float) -> tuple[float, float]:
    return math.cos(direction), math.sin(direction)


@dataclass(frozen=True, kw_only=True)
class FlatTerrain(Terrain):
    """A level plane at ``height`` [m]."""

    kind = "flat"
    _public_names: ClassVar[Mapping[str, str]] = {"height_m": "height"}
    height_m: float = 0.0

    def __post_init__(self) -> None:
        super().__post_init__()
        self._set("height_m", check_real("height", self.height_m))

    def _surface(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.full(x.shape, self.height_m)


@dataclass(frozen=True, kw_only=True)
class RoughTerrain(Terrain):
    """A smooth random height field tiled with period ``period`` [m].

    Gaussian white noise on a periodic grid is band-pass filtered in Fourier space around
    the spatial frequency ``1/wavelength`` (Gaussian annulus of width ``0.5/wavelength``,
    mean removed), so the field is periodic by construction. It is then blended to zero
    inside the start-clear disc (exactly zero out to ``start_clear_radius + 3 * spacing``,
    quintic ramp over one wavelength) and scaled so that max |h| over the grid nodes equals
    ``amplitude``. Between nodes it is interpolated by bicubic Catmull-Rom (C1, exact at
    nodes, local 4x4 support so the start disc stays exactly level; it can overshoot the
    node maximum by a few percent between nodes).
    """

    kind = "rough"
    amplitude: float = 0.03
    wavelength: float = 0.3
    seed: int = 0
    period: float = 20.0
    _grid: np.ndarray = field(init=False, repr=False, compare=False)
    _n: int = field(init=False, repr=False, compare=False)
    _inv_dx: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        amp = check_real("amplitude", self.amplitude, lo=0.0)
        lam = check_real("wavelength", self.wavelength, lo=0.0, lo_open=True)
        seed = check_int("seed", self.seed)
        period = check_real("period", self.period, lo=2.0 * lam)
        self._set_all(amplitude=amp, wavelength=lam, seed=seed, period=period)
        n = max(8, math.ceil(period * ROUGH_NODES_PER_WAVELENGTH / lam))
        if n > MAX_TABLE_SIDE:
            raise ConfigError(
                "terrain.wavelength",
                f"too small for period {period:g} m: must be >= "
                f"{period * ROUGH_NODES_PER_WAVELENGTH / MAX_TABLE_SIDE:.3g} m, got {lam:g}",
            )
        dx = period / n
        rng = np.random.default_rng(seed)
        noise = rng.standard_normal((n, n))
        k = np.fft.fftfreq(n, d=dx)  # cycles per metre
        kr = np.hypot(k[None, :], k[:, None])
        k0 = 1.0 / lam
        filt = np.exp(-0.5 * ((kr - k0) / (0.5 * k0)) ** 2)
        filt[0, 0] = 0.0  # zero mean
        h = np.real(np.fft.ifft2(np.fft.fft2(noise) * filt))
        if self.start_clear_radius > 0.0:
            # Distance to the nearest periodic image of the origin, so every tile copy
            # matches (exact periodicity) and the origin's neighbourhood is level.
            c = np.arange(n) * dx
            c = np.minimum(c, period - c)
            r = np.hypot(c[None, :], c[:, None])
            r0 = self.start_clear_radius + 3.0 * dx  # > Catmull-Rom support (2*sqrt(2)*dx)
            t = np.clip((r - r0) / lam, 0.0, 1.0)
            h *= t**3 * (t * (6.0 * t - 15.0) + 10.0)
        peak = float(np.max(np.abs(h)))
        h = h * (amp / peak) if peak > 0.0 and amp > 0.0 else np.zeros_like(h)
        h.setflags(write=False)
        self._set("_grid", h)
        self._set("_n", n)
        self._set("_inv_dx", 1.0 / dx)

    @property
    def grid(self) -> np.ndarray:
        """Node heights [m], ``grid[j, i]`` at ``(i * spacing, j * spacing)`` (read-only)."""
        return self._grid

    @property
    def spacing(self) -> float:
        """Grid spacing [m] (``period / n``, at most ``wavelength / 10``)."""
        return self.period / self._n

    def _surface(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        # x and y go through the index and weight steps as one array: half the NumPy calls,
        # which is what a query of a few feet costs. Each element meets the same operations
        # as when x and y went separately, so the heights are bit for bit the same.
        m = x.size
        n: int = self._n
        uv = np.concatenate((x.ravel(), y.ravel())) * self._inv_dx
        iuv = np.floor(uv)
        idx = (iuv.astype(np.intp)[:, None] + _CR_OFFSETS) % n
        w = ((uv - iuv)[:, None] ** _POWERS) @ _CR
        vals = self._grid[idx[m:, :, None], idx[:m, None, :]]
        return np.einsum("...i,...ij,...j->...", w[m:], vals, w[:m]).reshape(x.shape)


@dataclass(frozen=True, kw_only=True)
class StepsTerrain(Terrain):
    """A staircase along the unit vector ``(cos direction, sin direction)``.

    With ``d`` the distance along that direction, the height is 0 for ``d < start_distance``
    and ``step_height * min(floor((d - start_distance) / depth) + 1, count)`` after: the first
    riser is at ``d = start_distance``, the next every ``depth`` metres. Risers are vertical
    (height is a step function; see :meth:`Terrain.normal` for the normal near a riser).
    """

    kind = "steps"
    _public_names: ClassVar[Mapping[str, str]] = {"step_height": "height"}
    step_height: float = 0.03
    depth: float = 0.3
    start_distance: float = 0.5
    direction: float = 0.0
    count: int | None = None
    _u: tuple[float, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        self._set("step_height", check_real("height", self.step_height))
        self._set("depth", check_real("depth", self.depth, lo=0.0, lo_open=True))
        self._set("start_distance", check_real("start_distance", self.start_distance, lo=0.0))
        self._set("direction", check_real("direction", self.direction))
        if self.count is not None:
            self._set("count", check_int("count", self.count))
        self._set("_u", _unit(self.direction))

    def _surface(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        c, s = self._u
        k = np.floor((x * c + y * s - self.start_distance) / self.depth) + 1.0
        k = np.maximum(k, 0.0)
        if self.count is not None:
            k = np.minimum(k, float(self.count))
        return self.step_height * k


@dataclass(frozen=True, kw_only=True)
class SlopeTerrain(Terrain):
    """Flat until ``start_distance`` along ``(cos direction, sin direction)``, then a plane
    rising at ``angle`` [rad] (negative = descending), continuous at the kink."""

    kind = "slope"
    angle: float = math.radians(10.0)
    direction: float = 0.0
    start_distance: float = 0.5
    _u: tuple[float, float] = field(init=False, repr=False, compare=False)
    _tan: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        super().__post_init__()
        lim = math.pi / 3.0
        self._set(
            "angle", check_real("angle", self.angle, lo=-lim, hi=lim, lo_open=True, hi_open=True)
        )
        self._set("direction", check_real("direction", self.direction))
        self._set("start_distance", check_real("start_distance", self.start_distance, lo=0.0))
        self._set("_u", _unit(self.direction))
        self._set("_tan", math.tan(self.angle))

    def _surface(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        c, s = self._u
        return self._tan * np.maximum(x * c + y * s - self.start_distance, 0.0)


# The kinds by their scenario names: keyword parameters only, defaults from the dataclasses.
flat = FlatTerrain.from_params
rough = RoughTerrain.from_params
steps = StepsTerrain.from_params
slope = SlopeTerrain.from_params
