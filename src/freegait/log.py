"""The per-tick log of an episode: ground truth, controller state and command, as arrays.

Besides the arrays every log has, a recorder may be given, on every tick, these optional
per-tick fields (names and shapes for the simulation loop to follow; ``n`` legs):

- ``phase`` (T, n) int8: the controller's phase of each leg, :data:`PHASE_CODES`
  (0 support, 1 lift, 2 transfer, 3 lower); strings such as ``"lift"`` are accepted.
- ``foot_targets_in_body`` (T, n, 3) [m]: the foot targets sent, in the body frame.
- ``joint_targets`` (T, n, 3) [rad]: the joint targets sent.
- ``joints_measured`` (T, n, 3) [rad]: the joint angles sensed.
- ``catches`` (T,) int: cumulative catch-reflex firings.
- ``aborts`` (T,) int: cumulative swings aborted back to their lift-off point.

and ``events``: a list of ``(time [s], leg, kind)`` with ``kind`` one of
:data:`EVENT_KINDS` and ``leg`` the leg index (``-1`` for events of the whole robot, such
as ``"escape"``). They are saved in ``log.npz`` as the structured array ``events`` with
fields ``time`` (float64), ``leg`` (int16) and ``kind`` (unicode).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]

_ARRAYS = (
    "time",
    "body_xyz",
    "body_rpy",
    "com_xyz",
    "feet_in_world",
    "contact",
    "stance",
    "margin",
    "fallen",
    "violation",
    "command_index",
    "steps",
    "retries",
    "escapes",
    "escaping",
)
#: Per-tick arrays a log has only when the recorder was given them, with their dtypes.
OPTIONAL_ARRAYS: dict[str, Any] = {
    "phase": np.int8,
    "foot_targets_in_body": np.float64,
    "joint_targets": np.float64,
    "joints_measured": np.float64,
    "catches": np.int64,
    "aborts": np.int64,
}
#: Codes of the ``phase`` array.
PHASE_CODES = {"support": 0, "lift": 1, "transfer": 2, "lower": 3}
#: Kinds of logged events.
EVENT_KINDS = (
    "lift", "touchdown", "return", "refusal", "catch", "abort", "escape", "restep", "deadlock",
    "righting", "reach",
)
#: The dtype of the ``events`` array.
EVENT_DTYPE = np.dtype([("time", np.float64), ("leg", np.int16), ("kind", "U9")])


def phase_codes(phases: Any) -> NDArray[np.int8]:
    """Phase codes (n,) of one tick from codes or names (``"support"``, ``"lift"``, ...)."""
    values = list(phases)
    if all(isinstance(v, str) for v in values):
        unknown = [v for v in values if v not in PHASE_CODES]
        if unknown:
            raise ValueError(f"phase: unknown phase {unknown[0]!r}; allowed: {list(PHASE_CODES)}")
        values = [PHASE_CODES[v] for v in values]
    return np.asarray(values, dtype=np.int8)


def event_array(events: Any) -> NDArray[Any]:
    """The structured ``events`` array of ``(time, leg, kind)`` tuples, in time order."""
    rows = [(float(t), int(leg), str(kind)) for t, leg, kind in events]
    for _, _, kind in rows:
        if kind not in EVENT_KINDS:
            raise ValueError(f"events: unknown kind {kind!r}; allowed: {list(EVENT_KINDS)}")
    out = np.array(rows, dtype=EVENT_DTYPE)
    return out[np.argsort(out["time"], kind="stable")]


@dataclass
class EpisodeLog:
    """Arrays over ``T`` control ticks, plus the episode's metadata.

    Attributes:
        time: (T,) [s].
        body_xyz: (T, 3) body centre [m] in the world.
        body_rpy: (T, 3) body roll, pitch, yaw [rad] (Z-Y-X Euler, body to world).
        com_xyz: (T, 3) centre of mass [m] in the world.
        feet_in_world: (T, n, 3) feet [m].
        contact: (T, n) feet on the ground (ground truth).
        stance: (T, n) feet the controller treats as supporting.
        margin: (T,) static stability margin [m] (ground truth).
        fallen: (T,) the simulator detected a fall at this tick.
        violation: (T,) a workspace violation at this tick.
        command_index: (T,) index of the command in force.
        steps, retries, escapes: (T,) cumulative completed swings, refused footholds and
            deadlock escapes.
        escaping: (T,) trajectory-free escape in progress.
        phase, foot_targets_in_body, joint_targets, joints_measured, catches, aborts:
            optional per-tick arrays (module docstring), None when not recorded.
        events: structured array of events (:data:`EVENT_DTYPE`), empty when none.
        meta: JSON-serialisable metadata: ``leg_names``, ``commands`` (list of dicts with
            ``t, radius, crab, max_speed, max_yaw_rate``), ``characteristic_length`` [m],
            ``control_dt`` [s], ``speed`` [m/s], ``stroke`` [m], ``swing_time`` [s],
            ``robot``, ``terrain`` (description dict), ``sim``, ``wall_time_s``, ``stance``
            (the robot's standing height [m], reference feet [m] and workspaces [m], as
            ``freegait robot inspect`` prints them).
    """

    time: Array
    body_xyz: Array
    body_rpy: Array
    com_xyz: Array
    feet_in_world: Array
    contact: NDArray[np.bool_]
    stance: NDArray[np.bool_]
    margin: Array
    fallen: NDArray[np.bool_]
    violation: NDArray[np.bool_]
    command_index: NDArray[np.int64]
    steps: NDArray[np.int64]
    retries: NDArray[np.int64]
    escapes: NDArray[np.int64]
    escaping: NDArray[np.bool_]
    meta: dict[str, Any] = field(default_factory=dict)
    phase: NDArray[np.int8] | None = None
    foot_targets_in_body: Array | None = None
    joint_targets: Array | None = None
    joints_measured: Array | None = None
    catches: NDArray[np.int64] | None = None
    aborts: NDArray[np.int64] | None = None
    events: NDArray[Any] = field(default_factory=lambda: np.zeros(0, dtype=EVENT_DTYPE))

    @property
    def n_ticks(self) -> int:
        return len(self.time)

    def swinging(self) -> NDArray[np.bool_]:
        """(T, n) legs out of support: from ``phase`` (non-zero) when logged, else from
        ``stance`` (False)."""
        if self.phase is not None:
            out: NDArray[np.bool_] = np.asarray(self.phase) != 0
            return out
        return ~np.asarray(self.stance, dtype=bool)

    def save(self, path: str | Path) -> None:
        """Write the log as a compressed ``.npz`` (metadata as JSON inside)."""
        arrays = {name: getattr(self, name) for name in _ARRAYS}
        for name in OPTIONAL_ARRAYS:
            if getattr(self, name) is not None:
                arrays[name] = getattr(self, name)
        np.savez_compressed(path, meta=np.array(json.dumps(self.meta)), events=self.events,
                            **arrays)

    @classmethod
    def load(cls, path: str | Path) -> EpisodeLog:
        with np.load(path) as data:
            arrays = {name: data[name] for name in _ARRAYS}
            arrays |= {name: data[name] for name in OPTIONAL_ARRAYS if name in data}
            if "events" in data:
                arrays["events"] = data["events"]
            meta = json.loads(str(data["meta"]))
        return cls(**arrays, meta=meta)

    def events_of(self, kind: str, leg: int | None = None) -> NDArray[Any]:
        """The events of one kind (and leg, when given)."""
        keep = self.events["kind"] == kind
        if leg is not None:
            keep &= self.events["leg"] == leg
        return self.events[keep]


#: dtypes of the arrays every log has (float64 when not named).
_DTYPES: dict[str, Any] = {
    "contact": bool,
    "stance": bool,
    "fallen": bool,
    "violation": bool,
    "escaping": bool,
    "command_index": np.int64,
    "steps": np.int64,
    "retries": np.int64,
    "escapes": np.int64,
}


class LogRecorder:
    """Accumulates ticks and builds an :class:`EpisodeLog`.

    Each tick is written as one row of a preallocated structured array (its capacity
    doubles when full), so that a long episode holds its log as arrays, not as rows of
    Python objects; :meth:`build` takes the fields out as the log's arrays.

    Args:
        capacity: ticks to preallocate for (the buffer grows past it as needed).
    """

    def __init__(self, capacity: int = 1024) -> None:
        self._capacity = max(int(capacity), 1)
        self._names: tuple[str, ...] = ()
        self._shaped: list[tuple[int, tuple[int, ...]]] = []
        self._optional: set[str] = set()
        self._rows: NDArray[Any] | None = None
        self._events: list[tuple[float, int, str]] = []
        self._ticks = 0

    def record(self, events: Any = (), **row: Any) -> None:
        """One tick: every field of :class:`EpisodeLog`'s arrays, optionally the optional
        arrays (the same ones on every tick) and this tick's ``events``."""
        unknown = row.keys() - _KNOWN
        if unknown:
            raise ValueError(f"record: unknown field {sorted(unknown)[0]!r}")
        given = {name for name in OPTIONAL_ARRAYS if name in row}
        if self._ticks and given != self._optional:
            raise ValueError(f"record: optional fields {sorted(given ^ self._optional)} "
                             "must be given on every tick or on none")
        missing = [name for name in _ARRAYS if name not in row]
        if missing:
            raise ValueError(f"record: missing field {missing[0]!r}")
        checked = []
        for t, leg, kind in events:
            if kind not in EVENT_KINDS:
                raise ValueError(f"events: unknown kind {kind!r}; allowed: {list(EVENT_KINDS)}")
            checked.append((float(t), int(leg), str(kind)))
        if "phase" in given:
            row["phase"] = phase_codes(row["phase"])
        if self._rows is None:
            self._start(row, given)
        values = tuple([row[name] for name in self._names])
        for i, shape in self._shaped:
            value = values[i]
            if (value.shape if type(value) is np.ndarray else np.shape(value)) != shape:
                raise ValueError(f"record: field {self._names[i]!r} has shape "
                                 f"{np.shape(value)}, but {shape} on the first tick")
        rows = self._rows
        assert rows is not None
        if self._ticks == len(rows):
            grown = np.empty(2 * len(rows), dtype=rows.dtype)
            grown[: self._ticks] = rows
            self._rows = rows = grown
        rows[self._ticks] = values
        self._events.extend(checked)
        self._ticks += 1

    def _start(self, row: dict[str, Any], given: set[str]) -> None:
        """The first tick fixes each field's shape: the row's structured dtype."""
        names = (*_ARRAYS, *(name for name in OPTIONAL_ARRAYS if name in given))
        dtypes = {**{name: _DTYPES.get(name, np.float64) for name in _ARRAYS},
                  **OPTIONAL_ARRAYS}
        shapes = tuple(np.shape(row[name]) for name in names)
        self._rows = np.empty(self._capacity, dtype=np.dtype(
            [(name, dtypes[name], shape) for name, shape in zip(names, shapes, strict=True)]
        ))
        self._names, self._optional = names, given
        self._shaped = [(i, shape) for i, shape in enumerate(shapes) if shape]

    def build(self, meta: dict[str, Any]) -> EpisodeLog:
        if self._rows is None:
            arrays = {name: np.asarray([], dtype=_DTYPES.get(name, float)) for name in _ARRAYS}
        else:
            rows = self._rows[: self._ticks]
            arrays = {name: np.ascontiguousarray(rows[name]) for name in self._names}
        return EpisodeLog(**arrays, meta=meta, events=event_array(self._events))


_KNOWN = frozenset(_ARRAYS) | frozenset(OPTIONAL_ARRAYS)
