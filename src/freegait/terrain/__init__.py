"""Ground models known to the simulators (never to the controller).

World frame z up, SI units. Every terrain is defined on the whole plane (closed form or a
periodic tile of about 20 m), is vectorised over NumPy arrays, and is deterministic given
its parameters (random kinds draw only from ``numpy.random.default_rng(seed)``).
"""

from freegait.terrain.base import (
    DEFAULT_HOLE_DEPTH,
    DEFAULT_START_CLEAR_RADIUS,
    NORMAL_STEP,
    Heightfield,
    Terrain,
)
from freegait.terrain.cells import (
    ForbiddenCellsTerrain,
    SteppingStonesTerrain,
    forbidden_cells,
    stepping_stones,
)
from freegait.terrain.fields import (
    FlatTerrain,
    RoughTerrain,
    SlopeTerrain,
    StepsTerrain,
    flat,
    rough,
    slope,
    steps,
)
from freegait.terrain.registry import TERRAIN_KINDS, make_terrain, terrain_parameters

__all__ = [
    "DEFAULT_HOLE_DEPTH",
    "DEFAULT_START_CLEAR_RADIUS",
    "NORMAL_STEP",
    "TERRAIN_KINDS",
    "FlatTerrain",
    "ForbiddenCellsTerrain",
    "Heightfield",
    "RoughTerrain",
    "SlopeTerrain",
    "SteppingStonesTerrain",
    "StepsTerrain",
    "Terrain",
    "flat",
    "forbidden_cells",
    "make_terrain",
    "rough",
    "slope",
    "stepping_stones",
    "steps",
    "terrain_parameters",
]
