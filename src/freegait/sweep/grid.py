"""The grid of a sweep: the Cartesian product of its axes, as episodes with stable ids."""

from __future__ import annotations

import copy
import hashlib
import itertools
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from freegait.errors import ConfigError
from freegait.sweep.axes import (
    Axis,
    SweepError,
    canonical_json,
    format_value,
    is_scalar,
    short_hash,
)
from freegait.sweep.spec import SweepSpec

#: Hex digits of an episode id.
ID_LENGTH = 16


@dataclass(frozen=True, slots=True)
class Episode:
    """One point of the grid.

    Attributes:
        index: position in grid order (the first axis varies slowest).
        id: 16 hex digits, a hash of the base scenario and of this point's axis values: the
            same sweep always gives the same ids, whatever the engine, order or restart.
        choice: index of the value taken on each axis.
    """

    index: int
    id: str
    choice: tuple[int, ...]

    def values(self, axes: tuple[Axis, ...]) -> tuple[Any, ...]:
        return tuple(a.values[i] for a, i in zip(axes, self.choice, strict=True))

    def labels(self, axes: tuple[Axis, ...]) -> dict[str, str]:
        """Axis name -> the value's text (the value for scalars, the label otherwise)."""
        return {a.name: a.column_value(i) for a, i in zip(axes, self.choice, strict=True)}


def episode_id(spec: SweepSpec, values: Iterable[Any]) -> str:
    point = [[a.name, v] for a, v in zip(spec.axes, values, strict=True)]
    return short_hash({"base": spec.base, "point": point}, ID_LENGTH)


def iter_episodes(spec: SweepSpec) -> Iterator[Episode]:
    """Every episode of the sweep, in grid order, made as they are asked for.

    The ids are :func:`episode_id`'s, with the base hashed once: the canonical JSON of
    ``{"base": ..., "point": ...}`` is the base's text followed by the point's (keys sorted),
    so only the point is hashed per episode.
    """
    prefix = hashlib.sha256(('{"base":' + canonical_json(spec.base) + ',"point":').encode())
    texts = [[canonical_json([a.name, value]) for value in a.values] for a in spec.axes]
    ranges = [range(len(a.values)) for a in spec.axes]
    for index, choice in enumerate(itertools.product(*ranges)):
        h = prefix.copy()
        h.update(("[" + ",".join(t[i] for t, i in zip(texts, choice, strict=True)) + "]}")
                 .encode())
        yield Episode(index=index, id=h.hexdigest()[:ID_LENGTH], choice=choice)


def expand(spec: SweepSpec) -> list[Episode]:
    """Every episode of the sweep, in grid order."""
    return list(iter_episodes(spec))


def _describe(path: tuple[str | int, ...], upto: int) -> str:
    text = ""
    for part in path[:upto]:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else part)
    return text


def apply_values(
    base: Mapping[str, Any], axes: tuple[Axis, ...], values: Iterable[Any]
) -> dict[str, Any]:
    """A copy of the base scenario with each axis's field set to its value."""
    data = copy.deepcopy(dict(base))
    for axis, value in zip(axes, values, strict=True):
        node: Any = data
        path = axis.path
        for depth, part in enumerate(path[:-1]):
            nxt = path[depth + 1]
            if isinstance(part, int):
                if not isinstance(node, list) or part >= len(node):
                    raise SweepError(
                        f"axes.{axis.name}",
                        f"{_describe(path, depth + 1)} does not exist in the base scenario",
                    )
                node = node[part]
                continue
            if not isinstance(node, dict):
                raise SweepError(
                    f"axes.{axis.name}", f"{_describe(path, depth)} is not a table in the base "
                    "scenario"
                )
            if part not in node:
                if isinstance(nxt, int):
                    raise SweepError(
                        f"axes.{axis.name}",
                        f"{_describe(path, depth + 1)} does not exist in the base scenario",
                    )
                node[part] = {}
            node = node[part]
        last = path[-1]
        if isinstance(last, int):
            if not isinstance(node, list) or last >= len(node):
                raise SweepError(
                    f"axes.{axis.name}", f"{_describe(path, len(path))} does not exist in the "
                    "base scenario"
                )
        elif not isinstance(node, dict):
            raise SweepError(
                f"axes.{axis.name}",
                f"{_describe(path, len(path) - 1)} is not a table in the base scenario",
            )
        node[last] = copy.deepcopy(value)
    return data


def _axis_of_field(axes: tuple[Axis, ...], field: str) -> Axis | None:
    """The axis whose field the scenario error names (the longest match)."""
    best: Axis | None = None
    for axis in axes:
        name = axis.name
        hit = (
            field == name
            or field.startswith((name + ".", name + "["))
            or name.startswith((field + ".", field + "["))
        )
        if hit and (best is None or len(name) > len(best.name)):
            best = axis
    return best


def point_error(spec: SweepSpec, episode: Episode, exc: ConfigError) -> SweepError:
    """A scenario error of one grid point, named after the axis (or the base) it comes from."""
    axis = _axis_of_field(spec.axes, exc.field)
    point = ", ".join(
        f"{a.name} = {format_value(v) if is_scalar(v) else a.labels[i]}"
        for a, i, v in zip(spec.axes, episode.choice, episode.values(spec.axes), strict=True)
    )
    if axis is None:
        return SweepError(f"base.{exc.field}", f"{exc.message} (at grid point {point})")
    k = spec.axes.index(axis)
    value = axis.values[episode.choice[k]]
    if isinstance(value, str):
        shown = repr(value)
    elif is_scalar(value):
        shown = format_value(value)
    else:
        shown = f"value {axis.labels[episode.choice[k]]}"
    detail = exc.message if exc.field == axis.name else f"{exc.field}: {exc.message}"
    return SweepError(f"axes.{axis.name}", f"{shown}: {detail} (at grid point {point})")


def build_scenario(spec: SweepSpec, episode: Episode) -> Any:
    """The validated :class:`~freegait.scenario.Scenario` of one episode.

    Raises:
        SweepError: naming the axis (``axes.terrain.density``) or the base field at fault.
    """
    from freegait.scenario import scenario_from_dict

    try:
        data = apply_values(spec.base, spec.axes, episode.values(spec.axes))
        return scenario_from_dict(data, source="", source_path=spec.base_path)
    except SweepError:
        raise
    except ConfigError as exc:
        raise point_error(spec, episode, exc) from None


@dataclass(frozen=True)
class _Bad:
    """A bad grid point (exceptions with two arguments do not pickle back across processes)."""

    field: str
    message: str


def _build_chunk(spec: SweepSpec, episodes: list[Episode]) -> list[Any]:
    """Scenarios of consecutive episodes; stops at the first bad one (returned as _Bad)."""
    out: list[Any] = []
    for episode in episodes:
        try:
            out.append(build_scenario(spec, episode))
        except SweepError as exc:
            out.append(_Bad(exc.field, exc.message))
            break
    return out


def build_scenarios(
    spec: SweepSpec,
    episodes: list[Episode],
    mapper: Callable[..., Iterable[list[Any]]] | None = None,
    chunk: int = 16,
    on_done: Callable[[int], None] | None = None,
) -> list[Any]:
    """Build and validate every episode's scenario before anything runs.

    Args:
        mapper: ``map``-like callable (e.g. ``ProcessPoolExecutor.map``) to build chunks in
            parallel; results stay in grid order. Default: the built-in ``map``.
        on_done: called with the number of scenarios built after each chunk.

    Raises:
        SweepError: for the first bad grid point in grid order.
    """
    chunks = [episodes[i : i + chunk] for i in range(0, len(episodes), chunk)]
    run = mapper if mapper is not None else map
    out: list[Any] = []
    for built in run(_build_chunk, itertools.repeat(spec), chunks):
        for item in built:
            if isinstance(item, _Bad):
                raise SweepError(item.field, item.message)
        out.extend(built)
        if on_done is not None:
            on_done(len(built))
    return out


def axis_probes(spec: SweepSpec) -> list[Episode]:
    """One grid point per value of each axis, the other axes at their first value, in grid
    order: what :func:`check_axes` builds (the sum, not the product, of the axis lengths)."""
    choices: set[tuple[int, ...]] = set()
    for k, axis in enumerate(spec.axes):
        for i in range(len(axis.values)):
            choices.add(tuple(i if j == k else 0 for j in range(len(spec.axes))))
    sizes = [len(a.values) for a in spec.axes]

    def index(choice: tuple[int, ...]) -> int:
        out = 0
        for i, n in zip(choice, sizes, strict=True):
            out = out * n + i
        return out

    probes = []
    for choice in sorted(choices, key=index):
        values = [a.values[i] for a, i in zip(spec.axes, choice, strict=True)]
        probes.append(Episode(index=index(choice), id=episode_id(spec, values), choice=choice))
    return probes


def check_axes(spec: SweepSpec) -> None:
    """Validate every value of every axis as a scenario field, before anything runs.

    Raises:
        SweepError: for the first bad probe of :func:`axis_probes`, named after its axis.
    """
    for probe in axis_probes(spec):
        build_scenario(spec, probe)
