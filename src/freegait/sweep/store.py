"""The results store of a sweep directory: crash-safe, resumable, one writer at a time.

Layout of ``DIR``:

- ``sweep.json``: the sweep's identity (``sweep_hash``, name), format version, and the
  hash of the code that ran its episodes (``code_hash``): episodes finished by other code
  (another version of freegait, or its sources edited) are run again, not resumed.
- ``sweep.toml``: the sweep file's text as last run.
- ``episodes.jsonl``: one JSON line per finished episode, appended (flush + fsync) by the
  one process that drives the sweep as each episode ends; the truth the rest is made from.
  A partial last line (a process killed mid-write) is dropped and truncated on restart;
  an episode id seen twice keeps its first line.
- ``results.csv``, ``summary.json``, ``summary.md``, ``*.png``: written from the JSONL when
  every episode is done, each under a temporary name and renamed into place.
- ``.lock``: ``flock``-ed while a sweep runs, so two sweeps never write one directory.
"""

from __future__ import annotations

import csv
import fcntl
import functools
import hashlib
import io
import json
import os
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from freegait.outputs import to_json, write_atomic
from freegait.sweep.spec import SweepError, SweepSpec

FORMAT_VERSION = 1
META_FILE = "sweep.json"
SOURCE_FILE = "sweep.toml"
EPISODES_FILE = "episodes.jsonl"
RESULTS_FILE = "results.csv"
LOCK_FILE = ".lock"
#: Files a sweep writes into its directory (plots ``*.png`` besides).
OWN_FILES = (META_FILE, SOURCE_FILE, EPISODES_FILE, RESULTS_FILE, "summary.json", "summary.md",
             LOCK_FILE)


def read_jsonl(path: Path, *, repair: bool = False) -> dict[str, dict[str, Any]]:
    """Episode records by id, in file order; a partial or unreadable last line is ignored
    (and, with ``repair``, cut off so the next append starts on a fresh line)."""
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return {}
    records: dict[str, dict[str, Any]] = {}
    good_end = 0
    pos = 0
    while pos < len(raw):
        nl = raw.find(b"\n", pos)
        if nl < 0:
            break  # a partial last line
        line = raw[pos:nl]
        pos = nl + 1
        try:
            record = json.loads(line)
        except (json.JSONDecodeError, UnicodeDecodeError):
            record = None
        if isinstance(record, dict) and isinstance(record.get("id"), str):
            records.setdefault(record["id"], record)
            good_end = pos
        elif line.strip():
            continue  # a damaged line in the middle: skip it, keep what follows
        else:
            good_end = pos
    if repair and good_end < len(raw):
        with open(path, "r+b") as fh:
            fh.truncate(good_end)
            fh.flush()
            os.fsync(fh.fileno())
    return records


@functools.cache
def code_hash() -> str:
    """SHA-256 over the freegait package's Python sources (paths and contents): the code
    that runs an episode. A sweep resumes only the episodes that this same code finished."""
    root = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


class SweepStore:
    """One sweep directory. Use as a context manager: it holds the directory's lock."""

    def __init__(self, out: str | Path) -> None:
        self.dir = Path(out)
        self._lock: Any = None
        self._jsonl: Any = None
        self.records: dict[str, dict[str, Any]] = {}

    # ---- opening -------------------------------------------------------------------------
    def __enter__(self) -> SweepStore:
        try:
            self.dir.mkdir(parents=True, exist_ok=True)
        except (FileExistsError, NotADirectoryError):
            raise SweepError("--out", f"not a directory: {self.dir}") from None
        except OSError as exc:
            raise SweepError("--out", f"cannot create {self.dir}: {exc}") from None
        self._lock = open(self.dir / LOCK_FILE, "a+b")  # held until __exit__
        try:
            fcntl.flock(self._lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._lock.close()
            self._lock = None
            raise SweepError(
                "--out", f"another sweep is running in {self.dir} (its lock is held)"
            ) from None
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self._jsonl is not None:
            self._jsonl.close()
            self._jsonl = None
        if self._lock is not None:
            fcntl.flock(self._lock.fileno(), fcntl.LOCK_UN)
            self._lock.close()
            self._lock = None

    def adopt(self, spec: SweepSpec, *, force: bool = False) -> None:
        """Make this directory ``spec``'s, and load the episodes already finished.

        A directory of another sweep (different base scenario or axes), or one holding other
        files, is refused unless ``force``; then the finished episodes that are also episodes
        of ``spec`` (same ids) are kept and the rest dropped.
        """
        meta_path = self.dir / META_FILE
        meta: dict[str, Any] | None = None
        if meta_path.exists():
            try:
                meta = json.loads(meta_path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                meta = None
        if meta is None:
            others = sorted(
                p.name for p in self.dir.iterdir()
                if p.name != LOCK_FILE and not p.name.startswith(".")
            )
            if others and not force:
                raise SweepError(
                    "--out", f"{self.dir} is not a sweep directory and is not empty (holds "
                    f"{', '.join(others[:3])}{', ...' if len(others) > 3 else ''}); choose "
                    "another or give --force"
                )
        elif meta.get("sweep_hash") != spec.sweep_hash and not force:
            raise SweepError(
                "--out", f"{self.dir} holds another sweep ({meta.get('name', '?')!r}, a "
                "different base scenario or axes); choose another directory, or give --force "
                "to reuse its matching episodes and drop the rest"
            )
        self.records = read_jsonl(self.dir / EPISODES_FILE, repair=True)
        if self.records and (meta is None or meta.get("code_hash") != code_hash()):
            print(f"freegait: warning: {self.dir}: its {len(self.records)} finished episodes "
                  "were run by other code (another version of freegait, or its sources "
                  "changed); they are run again", file=sys.stderr)
            self.records = {}
            self._rewrite_jsonl()
        if meta is not None and meta.get("sweep_hash") != spec.sweep_hash:
            from freegait.sweep.grid import expand

            keep = {e.id for e in expand(spec)}
            self.records = {k: v for k, v in self.records.items() if k in keep}
            self._rewrite_jsonl()
        new_meta = {
            "format": FORMAT_VERSION,
            "name": spec.name,
            "sweep_hash": spec.sweep_hash,
            "code_hash": code_hash(),
            "episodes": spec.n_episodes,
            "axes": [a.name for a in spec.axes],
        }
        write_atomic(meta_path, to_json(new_meta))
        if spec.source:
            write_atomic(self.dir / SOURCE_FILE, spec.source)

    def _rewrite_jsonl(self) -> None:
        text = "".join(to_json(r, indent=None) + "\n" for r in self.records.values())
        write_atomic(self.dir / EPISODES_FILE, text)

    # ---- appending -----------------------------------------------------------------------
    def append(self, record: Mapping[str, Any]) -> None:
        """Record one finished episode: one line, flushed and fsync-ed before returning."""
        if record["id"] in self.records:
            return
        line = to_json(record, indent=None) + "\n"
        if self._jsonl is None:
            self._jsonl = open(self.dir / EPISODES_FILE, "ab")  # noqa: SIM115
        self._jsonl.write(line.encode("utf-8"))
        self._jsonl.flush()
        os.fsync(self._jsonl.fileno())
        self.records[record["id"]] = json.loads(line)

    # ---- outputs -------------------------------------------------------------------------
    def write_csv(self, name: str, header: list[str], rows: Iterator[list[str]]) -> Path:
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows)
        path = self.dir / name
        write_atomic(path, buf.getvalue())
        return path

    def write_text(self, name: str, text: str) -> Path:
        path = self.dir / name
        write_atomic(path, text)
        return path
