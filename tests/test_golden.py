"""Golden episodes: refactoring and speed work must not change what the robot does.

Each scenario in ``tests/golden/`` is run and compared with ``tests/golden/expected.json``:
every metric (wall-clock time excluded) and a SHA-256 of every logged array. The kinematic
episodes must match bit for bit; the MuJoCo ones must match on the machine that wrote the
file. A change of behaviour made on purpose regenerates the file with::

    FREEGAIT_REGENERATE_GOLDEN=1 python -m pytest tests/test_golden.py

and says why in its commit message.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from freegait.run import run_episode
from freegait.scenario import load_scenario

GOLDEN = Path(__file__).parent / "golden"
EXPECTED = GOLDEN / "expected.json"
#: The arrays hashed: the log's fields as of the golden file (later additions are not).
HASHED = (
    "time", "body_xyz", "body_rpy", "com_xyz", "feet_in_world", "contact", "stance",
    "margin", "fallen", "violation", "command_index", "steps", "retries", "escapes",
    "escaping",
)
#: Metrics that depend on the machine's speed, not on the robot's behaviour.
UNTIMED = ("wall_time_s",)
SCENARIOS = sorted(GOLDEN.glob("*.toml"))


def _plain(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return _plain(value.item())
    return value


def fingerprint(path: Path) -> dict[str, Any]:
    """Metrics and array hashes of one golden episode."""
    result = run_episode(load_scenario(path), progress=False)
    log = result.log
    hashes = {}
    for name in HASHED:
        array = np.ascontiguousarray(getattr(log, name))
        digest = hashlib.sha256(str(array.dtype).encode() + str(array.shape).encode())
        digest.update(array.tobytes())
        hashes[name] = digest.hexdigest()
    metrics = {k: v for k, v in result.metrics.items() if k not in UNTIMED}
    return {"metrics": _plain(metrics), "arrays": hashes}


def _expected() -> dict[str, Any]:
    return json.loads(EXPECTED.read_text(encoding="utf-8"))


def test_every_golden_scenario_has_a_record() -> None:
    if os.environ.get("FREEGAIT_REGENERATE_GOLDEN"):
        pytest.skip("regenerating")
    assert len(SCENARIOS) >= 12
    assert sorted(_expected()) == [p.stem for p in SCENARIOS]


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_golden_episode(path: Path) -> None:
    got = fingerprint(path)
    if os.environ.get("FREEGAIT_REGENERATE_GOLDEN"):
        record = json.loads(EXPECTED.read_text()) if EXPECTED.exists() else {}
        record[path.stem] = got
        EXPECTED.write_text(json.dumps(dict(sorted(record.items())), indent=1) + "\n")
        return
    want = _expected()[path.stem]
    assert got["metrics"] == want["metrics"]
    changed = [k for k in HASHED if got["arrays"][k] != want["arrays"][k]]
    assert not changed, f"logged arrays changed: {changed}"
