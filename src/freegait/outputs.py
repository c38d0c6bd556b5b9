"""Writing files: atomic replacement, one JSON rule, an episode's output directory.

- **Atomic writes.** A file is written under a temporary name in its target directory and
  renamed into place (``os.replace``; no fsync: the guarantee is "old or new, never half",
  not durability across a power cut). Files get the ordinary mode ``0o666`` less the umask.
  :class:`AtomicFiles` does the same for several files of one directory, all or nothing.
- **JSON.** :func:`json_safe` is the one rule for numbers JSON cannot hold: NaN becomes
  ``null`` (no value) and ``+inf``/``-inf`` the strings ``"inf"``/``"-inf"``;
  :func:`decode_number` maps the strings back. numpy scalars and arrays become plain
  numbers and lists, tuples lists.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from freegait.errors import ConfigError

#: Directories of pseudo file systems: never an output directory.
PSEUDO_ROOTS = (Path("/proc"), Path("/sys"), Path("/dev"))


# ---- JSON -----------------------------------------------------------------------------------
def json_safe(value: Any) -> Any:
    """A copy of ``value`` that :func:`json.dumps` writes as strict JSON (see the module)."""
    if isinstance(value, float):
        if math.isnan(value):
            return None
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return value
    if isinstance(value, Mapping):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return json_safe(value.tolist())
    if isinstance(value, np.generic):
        return json_safe(value.item())
    return value


def to_json(value: Any, *, indent: int | None = 2) -> str:
    """Strict JSON text of ``value`` under :func:`json_safe`'s rule (one line if no indent)."""
    text = json.dumps(json_safe(value), indent=indent, allow_nan=False)
    return text + "\n" if indent is not None else text


def decode_number(value: Any) -> Any:
    """``"inf"``/``"-inf"`` back to floats; anything else unchanged."""
    if value == "inf":
        return math.inf
    if value == "-inf":
        return -math.inf
    return value


# ---- atomic files ---------------------------------------------------------------------------
def file_mode() -> int:
    """The mode of an ordinary new file: ``0o666`` less the process umask."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def temp_beside(target: Path) -> Path:
    """A new empty file in ``target``'s directory, hidden, with the ordinary mode."""
    stem, dot, ext = target.name.rpartition(".")
    if not dot:
        stem, ext = target.name, ""
    fd, name = tempfile.mkstemp(dir=target.parent, prefix=f".{stem}-",
                                suffix=f".partial{dot}{ext}")
    os.close(fd)
    os.chmod(name, file_mode())  # mkstemp makes 0600
    return Path(name)


def discard(path: Path) -> None:
    with contextlib.suppress(OSError):
        path.unlink()


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Replace ``path`` with ``data`` (text as UTF-8) atomically; returns the path."""
    target = Path(path)
    tmp = temp_beside(target)
    try:
        if isinstance(data, str):
            tmp.write_text(data, encoding="utf-8")
        else:
            tmp.write_bytes(data)
        os.replace(tmp, target)
    except BaseException:
        discard(tmp)
        raise
    return target


class AtomicFiles:
    """Several files of one directory, published together or not at all.

    ::

        with AtomicFiles(out) as files:
            files.write("metrics.json", text)
            plot(files.path("gait.png"))   # a temporary path to write to
        files.final  # name -> final path, once every file was written

    On an exception inside the block every temporary file is deleted and nothing is renamed.
    """

    def __init__(self, out_dir: str | Path) -> None:
        self.dir = Path(out_dir)
        self.pending: dict[str, Path] = {}
        self.final: dict[str, Path] = {}

    def __enter__(self) -> AtomicFiles:
        self.dir.mkdir(parents=True, exist_ok=True)
        return self

    def path(self, name: str) -> Path:
        """A temporary path that becomes ``dir/name`` when the block ends."""
        if name in self.pending:
            return self.pending[name]
        self.pending[name] = temp_beside(self.dir / name)
        return self.pending[name]

    def write(self, name: str, data: str | bytes) -> None:
        tmp = self.path(name)
        if isinstance(data, str):
            tmp.write_text(data, encoding="utf-8")
        else:
            tmp.write_bytes(data)

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if kind is not None:
            for tmp in self.pending.values():
                discard(tmp)
            return
        for name, tmp in self.pending.items():
            os.replace(tmp, self.dir / name)
            self.final[name] = self.dir / name


# ---- output directories ---------------------------------------------------------------------
def check_output_dir(out: str | Path, field: str = "--out") -> Path:
    """Refuse, before any work, an output directory that cannot be written.

    Refused: a path that is a file (or under one), inside a pseudo file system (``/proc``,
    ``/sys``, ``/dev``), or where a file cannot be created. The check creates and removes a
    probe file; directories it had to create for it are removed again.

    Raises:
        ConfigError: on ``field``, one line saying why.
    """
    path = Path(out).expanduser()
    resolved = path.resolve()
    for root in PSEUDO_ROOTS:
        if resolved == root or root in resolved.parents:
            raise ConfigError(field, f"{path} is inside {root}, a pseudo file system; "
                                     "choose a directory on a disk")
    if path.exists() and not path.is_dir():
        raise ConfigError(field, f"{path} is a file, not a directory")
    created = [p for p in (path, *path.parents) if not p.exists()]
    try:
        path.mkdir(parents=True, exist_ok=True)
        discard(temp_beside(path / "probe"))
    except (NotADirectoryError, FileExistsError):
        raise ConfigError(field, f"{path} is under a file, not a directory") from None
    except OSError as exc:
        raise ConfigError(field, f"cannot write into {path}: {exc.strerror or exc}") from None
    finally:
        for p in created:  # innermost first
            with contextlib.suppress(OSError):
                p.rmdir()
    return path
