"""The terrain abstraction shared by all kinds, and the sampled :class:`Heightfield`.

World frame: z up, SI units (m, rad). A terrain has a continuous *surface* (the ground as
if there were no holes) and a *solidity* predicate. Where the ground is not solid (a hole)
the physical height is the hole floor, ``surface - hole_depth``. Every kind is defined on
the whole plane (closed form or periodic tiling), so no query ever fails for being far away.
"""

from __future__ import annotations

import dataclasses
import math
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike

from freegait.errors import ConfigError
from freegait.terrain._checks import check_real

#: Half-width [m] of the central finite difference used by :meth:`Terrain.normal`.
NORMAL_STEP = 1e-4

#: Default depth [m] of holes below the surrounding surface.
DEFAULT_HOLE_DEPTH = 0.3

#: Default radius [m] around the origin that random terrains keep solid and level.
DEFAULT_START_CLEAR_RADIUS = 0.35


@dataclass(frozen=True, eq=False)
class Heightfield:
    """A regular grid of heights for a physics engine.

    ``heights[j, i]`` is the height [m] at ``(x_min + i*resolution, y_min + j*resolution)``.
    """

    x_min: float
    y_min: float
    resolution: float
    heights: np.ndarray

    def __post_init__(self) -> None:
        check_real("heightfield.resolution", self.resolution, lo=0.0, lo_open=True)
        check_real("heightfield.x_min", self.x_min)
        check_real("heightfield.y_min", self.y_min)
        h = np.array(self.heights, dtype=float)
        if h.ndim != 2 or h.shape[0] < 1 or h.shape[1] < 1:
            raise ConfigError(
                "terrain.heightfield.heights", f"must be a non-empty 2-D array, got {h.shape}"
            )
        h.setflags(write=False)
        object.__setattr__(self, "heights", h)

    @property
    def nx(self) -> int:
        """Number of columns (samples along x)."""
        return int(self.heights.shape[1])

    @property
    def ny(self) -> int:
        """Number of rows (samples along y)."""
        return int(self.heights.shape[0])

    @property
    def x_max(self) -> float:
        """x [m] of the last column."""
        return self.x_min + (self.nx - 1) * self.resolution

    @property
    def y_max(self) -> float:
        """y [m] of the last row."""
        return self.y_min + (self.ny - 1) * self.resolution

    def xs(self) -> np.ndarray:
        """x coordinates [m] of the columns, shape (nx,)."""
        return self.x_min + np.arange(self.nx) * self.resolution

    def ys(self) -> np.ndarray:
        """y coordinates [m] of the rows, shape (ny,)."""
        return self.y_min + np.arange(self.ny) * self.resolution


def sample_axes(
    x_min: float, x_max: float, y_min: float, y_max: float, resolution: float
) -> tuple[np.ndarray, np.ndarray]:
    """The sample coordinates ``(xs, ys)`` [m] of a grid from ``(x_min, y_min)`` at
    ``resolution`` covering ``[x_min, x_max] x [y_min, y_max]``: the last row/column lies at
    or just below the requested maximum."""
    # The epsilon keeps an exact multiple of the resolution from losing its last sample.
    nx = math.floor((x_max - x_min) / resolution + 1e-9) + 1
    ny = math.floor((y_max - y_min) / resolution + 1e-9) + 1
    return x_min + np.arange(nx) * resolution, y_min + np.arange(ny) * resolution


def kind_class(kind: object) -> type[Terrain]:
    """The class of the terrain kind named ``kind``, else ``ConfigError`` on ``terrain.kind``."""
    if not isinstance(kind, str) or kind not in KINDS:
        raise ConfigError(
            "terrain.kind", f"unknown kind {kind!r}; allowed: {', '.join(KINDS)}"
        )
    return KINDS[kind]


def terrain_from_params(kind: object, params: Mapping[str, Any]) -> Terrain:
    """The terrain of kind ``kind`` with public ``params`` (see :meth:`Terrain.from_params`)."""
    return kind_class(kind).from_params(**params)


def _as_xy(x: ArrayLike, y: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Float arrays of the broadcast shape of ``x`` and ``y``."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.shape != y.shape:
        x, y = np.broadcast_arrays(x, y)
    return x, y


def _jsonable(value: Any) -> Any:
    if isinstance(value, Terrain):
        return value.describe()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, tuple | list):
        return [_jsonable(v) for v in value]
    return value


#: Every concrete kind by name, filled as the kinds' classes are defined.
KINDS: dict[str, type[Terrain]] = {}


@dataclass(frozen=True, kw_only=True)
class Terrain(ABC):
    """Abstract ground. Concrete kinds are frozen dataclasses that implement
    :meth:`_surface` (and :meth:`_solid` if they have holes) on broadcast float arrays.

    Attributes:
        hole_depth: depth [m] of holes below the surrounding surface (> 0).
        start_clear_radius: radius [m] around the origin that random kinds keep solid and
            level; deterministic kinds (flat, steps, slope) accept and ignore it.
    """

    kind: ClassVar[str] = "abstract"
    #: False lets ``height`` skip the solidity test for kinds without holes (speed).
    has_holes: ClassVar[bool] = False
    #: Field name -> generator parameter name, where a field cannot reuse a method's name.
    _public_names: ClassVar[Mapping[str, str]] = {}

    hole_depth: float = DEFAULT_HOLE_DEPTH
    start_clear_radius: float = DEFAULT_START_CLEAR_RADIUS

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if not cls.__name__.startswith("_") and cls.kind != "abstract":
            KINDS[cls.kind] = cls

    @classmethod
    def parameters(cls) -> tuple[str, ...]:
        """Public parameter names (as in scenario files): the kind's own first."""
        init = {f.name for f in dataclasses.fields(cls) if f.init}
        own: list[str] = []
        for klass in cls.__mro__:
            for name in vars(klass).get("__annotations__", {}):
                if name in init and name not in own:
                    own.append(name)
        return tuple(cls._public_names.get(name, name) for name in own)

    @classmethod
    def from_params(cls, **params: Any) -> Terrain:
        """The terrain with public ``params`` (defaults: the dataclass's); an unknown name
        raises ``ConfigError`` naming ``terrain.<name>`` and the allowed ones."""
        allowed = cls.parameters()
        field_of = {public: name for name, public in cls._public_names.items()}
        for name in params:
            if name not in allowed:
                raise ConfigError(f"terrain.{name}",
                                  f"unknown field; allowed: {', '.join(allowed)}")
        return cls(**{field_of.get(k, k): v for k, v in params.items()})

    def __post_init__(self) -> None:
        self._set("hole_depth", check_real("hole_depth", self.hole_depth, lo=0.0, lo_open=True))
        self._set(
            "start_clear_radius",
            check_real("start_clear_radius", self.start_clear_radius, lo=0.0),
        )

    def _set(self, name: str, value: Any) -> None:
        """Assign on a frozen instance (normalised fields and cached tables)."""
        object.__setattr__(self, name, value)

    def _set_all(self, **values: Any) -> None:
        """:meth:`_set` each of ``values`` by name."""
        for name, value in values.items():
            self._set(name, value)

    # -- to implement ------------------------------------------------------------------
    @abstractmethod
    def _surface(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Surface height [m] ignoring holes, on same-shape float arrays."""

    def _solid(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Solidity on same-shape float arrays; default: solid everywhere."""
        return np.ones(x.shape, dtype=bool)

    # -- public API --------------------------------------------------------------------
    def surface(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Surface height [m] as if there were no holes (broadcast over ``x``, ``y`` [m])."""
        return self._surface(*_as_xy(x, y))

    def solid(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Bool array: True where a foot placed at ``(x, y)`` [m] finds support."""
        return self._solid(*_as_xy(x, y))

    def hole_floor(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Height [m] of a hole floor at ``(x, y)``: ``surface - hole_depth``."""
        return self._surface(*_as_xy(x, y)) - self.hole_depth

    def height(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Physical height [m]: the surface where solid, the hole floor inside holes."""
        x, y = _as_xy(x, y)
        s = self._surface(x, y)
        if not self.has_holes:
            return s
        return np.where(self._solid(x, y), s, s - self.hole_depth)

    def ground_height(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Height [m] where solid, ``-inf`` where a foot would find no support."""
        x, y = _as_xy(x, y)
        s = self._surface(x, y)
        if not self.has_holes:
            return s
        return np.where(self._solid(x, y), s, -np.inf)

    def normal(self, x: ArrayLike, y: ArrayLike) -> np.ndarray:
        """Unit upward surface normal, shape ``(..., 3)``.

        Central finite differences of the *surface* (holes ignored, so a hole floor has the
        normal of the surface above it) with half-step :data:`NORMAL_STEP` = 1e-4 m. Across
        a discontinuity (a step riser) the difference quotient is ``riser / 2e-4``, so within
        1e-4 m of a riser the normal is nearly horizontal.
        """
        x, y = _as_xy(x, y)
        h = NORMAL_STEP
        # One stacked surface call instead of four keeps the per-call overhead low.
        xs = np.stack([x + h, x - h, x, x])
        ys = np.stack([y, y, y + h, y - h])
        s = self._surface(xs, ys)
        gx = (s[0] - s[1]) / (2 * h)
        gy = (s[2] - s[3]) / (2 * h)
        n = np.stack([-gx, -gy, np.ones_like(gx)], axis=-1)
        return n / np.linalg.norm(n, axis=-1, keepdims=True)

    def heightfield(
        self, x_min: float, x_max: float, y_min: float, y_max: float, resolution: float
    ) -> Heightfield:
        """Sample :meth:`height` on a grid from ``(x_min, y_min)`` at ``resolution`` [m].

        The grid covers ``[x_min, x_max] x [y_min, y_max]``; the last row/column lies at or
        just below the requested maximum. Holes appear as pits ``hole_depth`` deep.
        """
        res = check_real("heightfield.resolution", resolution, lo=0.0, lo_open=True)
        x0 = check_real("heightfield.x_min", x_min)
        x1 = check_real("heightfield.x_max", x_max, lo=x0)
        y0 = check_real("heightfield.y_min", y_min)
        y1 = check_real("heightfield.y_max", y_max, lo=y0)
        xs, ys = sample_axes(x0, x1, y0, y1, res)
        return Heightfield(x0, y0, res, self.height(xs[None, :], ys[:, None]))

    def describe(self) -> dict[str, Any]:
        """Kind and parameters as a JSON-serialisable dict (nested for a base terrain)."""
        out: dict[str, Any] = {"kind": self.kind}
        for f in dataclasses.fields(self):
            if f.init:
                out[self._public_names.get(f.name, f.name)] = _jsonable(getattr(self, f.name))
        return out


__all__ = [
    "DEFAULT_HOLE_DEPTH",
    "DEFAULT_START_CLEAR_RADIUS",
    "KINDS",
    "NORMAL_STEP",
    "Heightfield",
    "Terrain",
    "kind_class",
    "sample_axes",
    "terrain_from_params",
]
