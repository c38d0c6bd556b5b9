"""Build a terrain from its kind name and parameters (scenario files, command line)."""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

from freegait.errors import ConfigError
from freegait.terrain.base import Terrain
from freegait.terrain.cells import forbidden_cells, stepping_stones
from freegait.terrain.fields import flat, rough, slope, steps

_GENERATORS: dict[str, Callable[..., Terrain]] = {
    "flat": flat,
    "rough": rough,
    "forbidden_cells": forbidden_cells,
    "stepping_stones": stepping_stones,
    "steps": steps,
    "slope": slope,
}

#: Every kind :func:`make_terrain` accepts, in documentation order.
TERRAIN_KINDS: tuple[str, ...] = tuple(_GENERATORS)


def terrain_parameters(kind: str) -> tuple[str, ...]:
    """Parameter names accepted by :func:`make_terrain` for ``kind``."""
    return tuple(inspect.signature(_generator(kind)).parameters)


def _generator(kind: object) -> Callable[..., Terrain]:
    if not isinstance(kind, str) or kind not in _GENERATORS:
        raise ConfigError(
            "terrain.kind", f"unknown kind {kind!r}; allowed: {', '.join(TERRAIN_KINDS)}"
        )
    return _GENERATORS[kind]


def make_terrain(kind: str, **params: Any) -> Terrain:
    """Construct the terrain ``kind`` with keyword ``params`` (the generator's arguments).

    ``make_terrain(**t.describe())`` rebuilds an equal terrain. Raises ``ConfigError`` for an
    unknown kind, an unknown parameter, or an invalid value, naming ``terrain.<field>``.
    """
    gen = _generator(kind)
    allowed = terrain_parameters(kind)
    for name in params:
        if name not in allowed:
            raise ConfigError(f"terrain.{name}", f"unknown field; allowed: {', '.join(allowed)}")
    return gen(**params)
