"""The per-tick log of an episode: ground truth, controller state and command, as arrays."""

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
        meta: JSON-serialisable metadata: ``leg_names``, ``commands`` (list of dicts with
            ``t, radius, crab, max_speed, max_yaw_rate``), ``characteristic_length`` [m],
            ``control_dt`` [s], ``speed`` [m/s], ``stroke`` [m], ``swing_time`` [s],
            ``robot``, ``terrain`` (description dict), ``sim``, ``wall_time_s``.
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

    @property
    def n_ticks(self) -> int:
        return len(self.time)

    def save(self, path: str | Path) -> None:
        """Write the log as a compressed ``.npz`` (metadata as JSON inside)."""
        arrays = {name: getattr(self, name) for name in _ARRAYS}
        np.savez_compressed(path, meta=np.array(json.dumps(self.meta)), **arrays)

    @classmethod
    def load(cls, path: str | Path) -> EpisodeLog:
        with np.load(path) as data:
            arrays = {name: data[name] for name in _ARRAYS}
            meta = json.loads(str(data["meta"]))
        return cls(**arrays, meta=meta)


class LogRecorder:
    """Accumulates ticks and builds an :class:`EpisodeLog`."""

    def __init__(self) -> None:
        self._rows: dict[str, list[Any]] = {name: [] for name in _ARRAYS}

    def record(self, **row: Any) -> None:
        for name in _ARRAYS:
            self._rows[name].append(row[name])

    def build(self, meta: dict[str, Any]) -> EpisodeLog:
        dtypes = {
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
        arrays = {
            name: np.asarray(values, dtype=dtypes.get(name, float))
            for name, values in self._rows.items()
        }
        return EpisodeLog(**arrays, meta=meta)
