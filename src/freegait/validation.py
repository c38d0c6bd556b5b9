"""Typed field readers shared by every file format (scenario, robot, sweep, terrain, MuJoCo).

Each reader takes a parsed TOML value and the *field path* it came from
(``commands[2].radius``, see :func:`join`) and either returns the value converted to a plain
Python type or raises :class:`~freegait.errors.ConfigError` (or the subclass given as
``error``) naming that path and what is allowed. :class:`Fields` reads one table: it refuses
unknown keys (listing the allowed ones) and reads each key with the same readers.

Messages follow one pattern, ``<field>: must be <what>, got <value>``; a number's bounds are
written as ``> 0``, ``>= 0`` or an interval ``[0, 1)``.
"""

from __future__ import annotations

import math
import numbers
import tomllib
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

from freegait.errors import ConfigError

T = TypeVar("T")

#: Largest angle magnitude [rad] a file may give; beyond it the number is almost surely in
#: degrees (a crab of 90 "rad" is 14 turns).
ANGLE_LIMIT = 2.0 * math.pi
#: Suffix of the degree form of an angle field (``crab_deg`` for ``crab``).
DEGREES_SUFFIX = "_deg"


def join(where: str, key: str | int) -> str:
    """The path of ``key`` inside ``where``: ``join("commands", 2) == "commands[2]"``,
    ``join("commands[2]", "t") == "commands[2].t"``, ``join("", "duration") == "duration"``."""
    if isinstance(key, int):
        return f"{where}[{key}]"
    return f"{where}.{key}" if where else key


def is_number(value: object) -> bool:
    """A TOML number (int or float, not bool), NaN included."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def as_float(value: object) -> float | None:
    """``value`` as a float if it is a TOML number (NaN included), else None."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    return float(value)


def _fmt(v: float) -> str:
    return "inf" if v == math.inf else "-inf" if v == -math.inf else f"{v:g}"


def bounds_text(
    lo: float = -math.inf, hi: float = math.inf, *, lo_open: bool = False, hi_open: bool = False
) -> str:
    """``"> 0"``, ``">= 0"``, ``"< 1"``, ``"in [0, 1)"`` or ``""`` (no bound)."""
    if lo == -math.inf and hi == math.inf:
        return ""
    if hi == math.inf:
        return f"{'>' if lo_open else '>='} {_fmt(lo)}"
    if lo == -math.inf:
        return f"{'<' if hi_open else '<='} {_fmt(hi)}"
    return f"in {'(' if lo_open else '['}{_fmt(lo)}, {_fmt(hi)}{')' if hi_open else ']'}"


def real(
    value: object,
    field: str,
    *,
    lo: float = -math.inf,
    hi: float = math.inf,
    lo_open: bool = False,
    hi_open: bool = False,
    finite: bool = True,
    unit: str = "",
    error: type[ConfigError] = ConfigError,
) -> float:
    """A number inside the bounds, as a float; NaN is always refused.

    ``finite=False`` lets ``inf``/``-inf`` through (still subject to the bounds). A bounded
    interval (both ends finite) is reported as ``a finite number in [lo, hi]`` whatever the
    fault; a one-sided bound as ``> lo`` (for a number out of range) or ``a number > lo``.
    """
    bound = bounds_text(lo, hi, lo_open=lo_open, hi_open=hi_open)
    suffix = f" {unit}" if unit and bound else ""
    two_sided = math.isfinite(lo) and math.isfinite(hi)
    if two_sided:
        what = f"a finite number {bound}{suffix}"
    elif bound:
        what = f"a number {bound}{suffix}"
    else:
        what = "a number"
    v = as_float(value)
    if v is None or math.isnan(v):
        raise error(field, f"must be {what}, got {value!r}")
    if finite and not math.isfinite(v):
        raise error(field, f"must be {what if two_sided else 'finite'}, got {value!r}")
    inside = (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not inside:
        raise error(field, f"must be {what if two_sided else bound + suffix}, got {value!r}")
    return v


def integer(
    value: object,
    field: str,
    *,
    lo: int | None = None,
    hi: int | None = None,
    error: type[ConfigError] = ConfigError,
) -> int:
    """An integer (booleans refused) inside ``[lo, hi]``."""
    if lo is not None and hi is not None:
        what = f"an integer in [{lo}, {hi}]"
    elif lo is not None:
        what = f"an integer >= {lo}"
    elif hi is not None:
        what = f"an integer <= {hi}"
    else:
        what = "an integer"
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise error(field, f"must be {what}, got {value!r}")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise error(field, f"must be {what}, got {v}")
    return v


def boolean(value: object, field: str, *, error: type[ConfigError] = ConfigError) -> bool:
    """``true`` or ``false`` (numbers refused)."""
    if not isinstance(value, bool):
        raise error(field, f"must be true or false, got {value!r}")
    return value


def text(value: object, field: str, *, error: type[ConfigError] = ConfigError) -> str:
    """A non-empty string."""
    if not isinstance(value, str) or not value:
        raise error(field, f"must be a non-empty string, got {value!r}")
    return value


def choice(
    value: object, field: str, choices: Sequence[str], *, error: type[ConfigError] = ConfigError
) -> str:
    """One of ``choices``."""
    if not isinstance(value, str) or value not in choices:
        raise error(field, f"must be one of {', '.join(choices)}, got {value!r}")
    return value


def vector(
    value: object,
    field: str,
    n: int,
    *,
    unit: str = "",
    what: str = "",
    error: type[ConfigError] = ConfigError,
) -> tuple[float, ...]:
    """A list of ``n`` finite numbers, as a tuple of floats (``what`` names the list's form
    in the message, e.g. ``"[x, y, z]"``)."""
    if not isinstance(value, (list, tuple)) or len(value) != n:
        form = what or f"a list of {n} numbers"
        where = f" in {unit}" if unit else ""
        raise error(field, f"must be {form}{where}, got {value!r}")
    return tuple(real(v, join(field, i), error=error) for i, v in enumerate(value))


def table(
    value: object, field: str, *, error: type[ConfigError] = ConfigError
) -> Mapping[str, Any]:
    """A TOML table."""
    if not isinstance(value, Mapping):
        raise error(field or "file", f"must be a table, got {value!r}")
    return value


def check_keys(
    data: Mapping[str, Any],
    allowed: Iterable[str],
    where: str,
    *,
    error: type[ConfigError] = ConfigError,
) -> None:
    """Refuse the first key of ``data`` not in ``allowed``, listing the allowed ones."""
    names = tuple(allowed)
    for key in data:
        if key not in names:
            raise error(join(where, str(key)), f"unknown field; allowed: {', '.join(names)}")


def reject_nan(value: object, where: str, *, error: type[ConfigError] = ConfigError) -> None:
    """Refuse NaN anywhere inside ``value`` (tables and lists walked), naming its path."""
    if isinstance(value, float) and math.isnan(value):
        raise error(where or "file", "NaN is not allowed")
    if isinstance(value, Mapping):
        for key, item in value.items():
            reject_nan(item, join(where, str(key)), error=error)
    elif isinstance(value, list):
        for i, item in enumerate(value):
            reject_nan(item, join(where, i), error=error)


def angle_value(
    value: object, field: str, *, degrees: bool = False, error: type[ConfigError] = ConfigError
) -> float:
    """An angle in [-2 pi, 2 pi] rad (or [-360, 360] deg with ``degrees``), in rad.

    Larger magnitudes are refused with a hint, since they are almost surely degrees given
    where radians are expected.
    """
    if degrees:
        return math.radians(real(value, field, lo=-360.0, hi=360.0, unit="deg", error=error))
    v = as_float(value)
    if v is not None and math.isfinite(v) and abs(v) > ANGLE_LIMIT:
        raise error(
            field,
            f"must be an angle in [-2 pi, 2 pi] rad, got {value!r} (for degrees write "
            f"{field.rsplit('.', 1)[-1]}{DEGREES_SUFFIX} = {value!r})",
        )
    return real(value, field, error=error)


class Fields:
    """One table of a file, read field by field.

    ``Fields(raw, "commands[2]", allowed)`` checks that ``raw`` is a table whose keys are all
    in ``allowed`` (an angle field ``crab`` also allows ``crab_deg``); each reader then takes a
    key and a default (``REQUIRED``: the key must be present) and names ``commands[2].<key>``
    in its errors.
    """

    REQUIRED: Any = object()

    def __init__(
        self,
        raw: object,
        where: str,
        allowed: Iterable[str] | None = None,
        *,
        error: type[ConfigError] = ConfigError,
    ) -> None:
        self.where, self.error = where, error
        self.data: Mapping[str, Any] = table(raw, where, error=error)
        if allowed is not None:
            check_keys(self.data, allowed, where, error=error)

    def __contains__(self, key: str) -> bool:
        return key in self.data

    def path(self, key: str | int) -> str:
        return join(self.where, key)

    def get(self, key: str, default: Any = None, *, hint: str = "") -> Any:
        """The raw value (``default`` if absent; absent and ``REQUIRED``: an error)."""
        if key in self.data:
            return self.data[key]
        if default is Fields.REQUIRED:
            raise self.error(self.path(key), f"missing{'; ' + hint if hint else ''}")
        return default

    def real(self, key: str, default: Any = REQUIRED, *, hint: str = "", **kw: Any) -> float:
        return real(self.get(key, default, hint=hint), self.path(key), error=self.error, **kw)

    def integer(self, key: str, default: Any = REQUIRED, **kw: Any) -> int:
        return integer(self.get(key, default), self.path(key), error=self.error, **kw)

    def boolean(self, key: str, default: Any = REQUIRED) -> bool:
        return boolean(self.get(key, default), self.path(key), error=self.error)

    def text(self, key: str, default: Any = REQUIRED) -> str:
        return text(self.get(key, default), self.path(key), error=self.error)

    def choice(self, key: str, choices: Sequence[str], default: Any = REQUIRED) -> str:
        return choice(self.get(key, default), self.path(key), choices, error=self.error)

    def vector(
        self, key: str, n: int, default: Any = REQUIRED, *, unit: str = "", what: str = ""
    ) -> tuple[float, ...]:
        return vector(self.get(key, default), self.path(key), n, unit=unit, what=what,
                      error=self.error)

    def table(self, key: str, allowed: Iterable[str] | None = None) -> Fields:
        return Fields(self.get(key, {}), self.path(key), allowed, error=self.error)

    def angle(self, key: str, default: Any = REQUIRED) -> float:
        """``key`` [rad] or ``key_deg`` [deg] (not both), in rad."""
        deg_key = key + DEGREES_SUFFIX
        if key in self.data and deg_key in self.data:
            raise self.error(
                self.path(deg_key), f"give either {key} [rad] or {deg_key} [deg], not both"
            )
        if deg_key in self.data:
            return angle_value(self.data[deg_key], self.path(deg_key), degrees=True,
                               error=self.error)
        return angle_value(self.get(key, default), self.path(key), error=self.error)


def with_degrees(names: Iterable[str], angles: Iterable[str]) -> tuple[str, ...]:
    """``names`` plus the ``<angle>_deg`` form of each of ``angles`` (for key lists)."""
    out = list(names)
    for name in angles:
        out.insert(out.index(name) + 1 if name in out else len(out), name + DEGREES_SUFFIX)
    return tuple(out)


def read_toml(
    path: Path, what: str, *, file_kind: str = "file", error: type[ConfigError] = ConfigError
) -> tuple[str, dict[str, Any]]:
    """The text and parsed content of a TOML file; every failure is one ``error`` on ``what``
    (a missing file is called a ``file_kind``: ``no such robot file: ...``)."""
    try:
        source = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error(what, f"no such {file_kind}: {path}") from None
    except IsADirectoryError:
        raise error(what, f"is a directory, not a TOML file: {path}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error(what, f"cannot read {path}: {exc}") from None
    return source, parse_toml(source, what, where=str(path), error=error)


def parse_toml(
    source: str, what: str, *, where: str = "", error: type[ConfigError] = ConfigError
) -> dict[str, Any]:
    """Parsed TOML text; a syntax error is one ``error`` on ``what``."""
    try:
        return tomllib.loads(source)
    except tomllib.TOMLDecodeError as exc:
        place = f" in {where}" if where else ""
        raise error(what, f"invalid TOML{place}: {exc}") from None


def load_toml_source(
    path_or_text: str | Path, what: str, *, error: type[ConfigError] = ConfigError
) -> tuple[str, dict[str, Any], Path | None]:
    """Text, parsed content and file of a file path or of TOML text.

    A :class:`~pathlib.Path`, or a string without a newline or ``=``, is a file; any other
    string is TOML text (file ``None``).
    """
    if isinstance(path_or_text, Path) or ("\n" not in path_or_text and "=" not in path_or_text):
        path = Path(path_or_text)
        source, data = read_toml(path, what, error=error)
        return source, data, path
    return path_or_text, parse_toml(path_or_text, what, error=error), None
