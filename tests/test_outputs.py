"""Atomic writes and the one JSON rule."""

from __future__ import annotations

import json
import math
import os
import stat
from pathlib import Path

import numpy as np
import pytest

from freegait.outputs import AtomicFiles, decode_number, file_mode, json_safe, to_json, write_atomic


def test_json_rule_nan_null_infinities_strings_round_trip() -> None:
    value = {"a": math.nan, "b": [math.inf, -math.inf, 1.5], "c": np.float64(2.0),
             "d": np.arange(3), "e": (1, 2), 3: np.int64(4)}
    text = to_json(value)
    assert json.loads(text) == {"a": None, "b": ["inf", "-inf", 1.5], "c": 2.0, "d": [0, 1, 2],
                                "e": [1, 2], "3": 4}
    assert "NaN" not in text and "Infinity" not in text
    back = [decode_number(v) for v in json.loads(text)["b"]]
    assert back == [math.inf, -math.inf, 1.5]
    assert json_safe(np.float64(math.nan)) is None
    assert to_json([1], indent=None) == "[1]"


def test_write_atomic_replaces_with_an_ordinary_mode(tmp_path: Path) -> None:
    target = tmp_path / "a.json"
    target.write_text("old")
    write_atomic(target, "new")
    assert target.read_text() == "new"
    assert stat.S_IMODE(os.stat(target).st_mode) == file_mode()
    write_atomic(target, b"\x00\x01")
    assert target.read_bytes() == b"\x00\x01"
    assert [p.name for p in tmp_path.iterdir()] == ["a.json"]


def test_atomic_files_all_or_nothing(tmp_path: Path) -> None:
    out = tmp_path / "out"
    with pytest.raises(RuntimeError), AtomicFiles(out) as files:
        files.write("one.txt", "1")
        files.path("two.bin").write_bytes(b"2")
        raise RuntimeError("disk full")
    assert list(out.iterdir()) == []  # nothing published, no temporary left
    with AtomicFiles(out) as files:
        files.write("one.txt", "1")
        files.path("two.bin").write_bytes(b"2")
        assert not (out / "one.txt").exists()  # not before the block ends
    assert files.final == {"one.txt": out / "one.txt", "two.bin": out / "two.bin"}
    assert sorted(p.name for p in out.iterdir()) == ["one.txt", "two.bin"]
    assert stat.S_IMODE(os.stat(out / "two.bin").st_mode) == file_mode()
