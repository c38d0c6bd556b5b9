"""Build a terrain from its kind name and parameters (scenario files, command line).

Each kind is its frozen dataclass (:mod:`freegait.terrain.fields`,
:mod:`freegait.terrain.cells`): the dataclass's fields are the kind's parameters and their
defaults, and its ``__post_init__`` validates them.
"""

from __future__ import annotations

from typing import Any

from freegait.terrain import cells, fields
from freegait.terrain.base import KINDS, Terrain, kind_class, terrain_from_params

#: Every kind :func:`make_terrain` accepts, in documentation order.
TERRAIN_KINDS: tuple[str, ...] = tuple(
    k.kind for k in (fields.FlatTerrain, fields.RoughTerrain, cells.ForbiddenCellsTerrain,
                     cells.SteppingStonesTerrain, fields.StepsTerrain, fields.SlopeTerrain)
)
assert set(TERRAIN_KINDS) == set(KINDS)


def terrain_parameters(kind: str) -> tuple[str, ...]:
    """Parameter names accepted by :func:`make_terrain` for ``kind``."""
    return kind_class(kind).parameters()


def make_terrain(kind: str, **params: Any) -> Terrain:
    """Construct the terrain ``kind`` with keyword ``params`` (its dataclass's parameters).

    ``make_terrain(**t.describe())`` rebuilds an equal terrain. Raises ``ConfigError`` for an
    unknown kind, an unknown parameter, or an invalid value, naming ``terrain.<field>``.
    """
    return terrain_from_params(kind, params)
