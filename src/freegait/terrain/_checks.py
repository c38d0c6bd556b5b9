"""Parameter validation shared by every terrain kind, on :mod:`freegait.validation`.

Each check raises :class:`~freegait.errors.ConfigError` naming ``terrain.<field>`` and the
allowed values, and returns the value converted to a plain Python type so that
``Terrain.describe()`` stays JSON-serialisable.
"""

from __future__ import annotations

from typing import Any

from freegait import validation
from freegait.errors import ConfigError

#: Largest side (in nodes or cells) of a precomputed periodic table; bounds memory to ~130 MB.
MAX_TABLE_SIDE = 4096


def check_real(name: str, value: object, **bounds: Any) -> float:
    """Return ``value`` as a finite float inside the interval, else raise ``ConfigError``
    naming ``terrain.<name>``: :func:`freegait.validation.real` (``bounds``: its ``lo``,
    ``hi``, ``lo_open``, ``hi_open``) under the terrain's prefix."""
    return validation.real(value, f"terrain.{name}", **bounds)


def check_int(name: str, value: object, *, lo: int = 0) -> int:
    """Return ``value`` as an int >= ``lo`` (bools rejected), else raise ``ConfigError``."""
    return validation.integer(value, f"terrain.{name}", lo=lo)


def table_side(name: str, period: float, pitch: float) -> int:
    """Number of table entries per side for a periodic tile of ``period`` at ``pitch`` [m]."""
    n = max(1, round(period / pitch))
    if n > MAX_TABLE_SIDE:
        raise ConfigError(
            f"terrain.{name}",
            f"too small for period {period:g} m: needs {n} entries per side, allowed at most "
            f"{MAX_TABLE_SIDE} (use {name} >= {period / MAX_TABLE_SIDE:.3g} m or a smaller period)",
        )
    return n
