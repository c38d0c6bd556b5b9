"""Parameter validation shared by every terrain kind.

Each check raises :class:`~freegait.errors.ConfigError` naming ``terrain.<field>`` and the
allowed values, and returns the value converted to a plain Python type so that
``Terrain.describe()`` stays JSON-serialisable.
"""

from __future__ import annotations

import math
import numbers

from freegait.errors import ConfigError

#: Largest side (in nodes or cells) of a precomputed periodic table; bounds memory to ~130 MB.
MAX_TABLE_SIDE = 4096


def _fmt(v: float) -> str:
    return "inf" if v == math.inf else "-inf" if v == -math.inf else f"{v:g}"


def check_real(
    name: str,
    value: object,
    *,
    lo: float = -math.inf,
    hi: float = math.inf,
    lo_open: bool = False,
    hi_open: bool = False,
) -> float:
    """Return ``value`` as a finite float inside the interval, else raise ``ConfigError``."""
    field = f"terrain.{name}"
    interval = f"{'(' if lo_open or lo == -math.inf else '['}{_fmt(lo)}, {_fmt(hi)}" + (
        ")" if hi_open or hi == math.inf else "]"
    )
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ConfigError(field, f"must be a finite number in {interval}, got {value!r}")
    v = float(value)
    ok = math.isfinite(v) and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not ok:
        raise ConfigError(field, f"must be a finite number in {interval}, got {v!r}")
    return v


def check_int(name: str, value: object, *, lo: int = 0) -> int:
    """Return ``value`` as an int >= ``lo`` (bools rejected), else raise ``ConfigError``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ConfigError(f"terrain.{name}", f"must be an integer >= {lo}, got {value!r}")
    v = int(value)
    if v < lo:
        raise ConfigError(f"terrain.{name}", f"must be an integer >= {lo}, got {v}")
    return v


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
