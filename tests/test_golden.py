"""Golden episodes: refactoring and speed work must not change what the robot does.

Each scenario in ``tests/golden/`` is run and compared with ``tests/golden/expected.json``:
every metric (wall-clock time excluded) and a SHA-256 of every logged array.

Floating-point results depend on the numeric platform: NumPy picks its arctangent and
exponential kernels by the CPU's vector extensions (AVX-512 or not), OpenBLAS its matrix
kernels, and MuJoCo's version its physics. The file holds one record per platform (NumPy
and MuJoCo versions, the vector extensions NumPy dispatches to, the kernel set OpenBLAS
chose for the CPU, the machine). On a platform
that has a record every episode must match it bit for bit. On any other platform the first
record is the reference: a kinematic episode must take the same decisions (every discrete
logged array bit for bit, every integer metric equal) and agree on every real metric to
``REAL_REL``; a MuJoCo episode, whose contacts amplify the last bit chaotically, must keep
its falls and stall verdict and its distance to ``MUJOCO_DISTANCE_REL``.

A change of behaviour made on purpose regenerates the file (this platform's record only)::

    FREEGAIT_REGENERATE_GOLDEN=1 python -m pytest tests/test_golden.py

and says why in its commit message. A new platform whose episodes pass the comparison with
the reference is added beside it with ``FREEGAIT_GOLDEN_ADD_PLATFORM=1``.
"""

from __future__ import annotations

import ctypes
import fcntl
import functools
import hashlib
import json
import math
import os
import platform
import sys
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
#: Arrays of decisions and counts: equal on every platform for a kinematic episode.
DISCRETE = (
    "time", "contact", "stance", "fallen", "violation", "command_index", "steps", "retries",
    "escapes", "escaping",
)
#: Metrics that depend on the machine's speed, not on the robot's behaviour.
UNTIMED = ("wall_time_s",)
SCENARIOS = sorted(GOLDEN.glob("*.toml"))
#: Relative (and absolute, [SI units]) agreement of real metrics across platforms.
REAL_REL = 1e-6
REAL_ABS = 1e-9
#: Relative agreement of a MuJoCo episode's distance across platforms.
MUJOCO_DISTANCE_REL = 0.05


@functools.cache
def blas_core() -> str | None:
    """The kernel set NumPy's OpenBLAS chose for this CPU (``None`` if it cannot be asked).

    OpenBLAS picks its kernels by CPU model, not by vector extensions alone. An AMD EPYC of
    family 26 runs its Haswell kernels, and its kinematic episodes differed in their last
    bits from the record made with the SkylakeX kernels (the kinematic simulator's Kabsch
    fit is an SVD in OpenBLAS's LAPACK); with ``OPENBLAS_CORETYPE=SkylakeX`` the same host
    reproduces that record bit for bit."""
    libs = Path(np.__file__).resolve().parent.parent / "numpy.libs"
    for lib in sorted(libs.glob("*openblas*")):
        loaded = ctypes.CDLL(str(lib))
        for name in ("scipy_openblas_get_corename64_", "openblas_get_corename64_",
                     "openblas_get_corename"):
            func = getattr(loaded, name, None)
            if func is not None:
                func.restype = ctypes.c_char_p
                return str(func().decode())
    return None


def numeric_platform() -> dict[str, Any]:
    """What decides the last bits of a result: library versions and vector kernels."""
    import mujoco
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return {
        "numpy": np.__version__,
        "mujoco": mujoco.__version__,
        "python": f"{sys.version_info.major}.{sys.version_info.minor}",
        "machine": platform.machine(),
        "simd": [k for k in __cpu_dispatch__ if __cpu_features__.get(k)],
        "blas_core": blas_core(),
    }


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


def _records() -> list[dict[str, Any]]:
    records: list[dict[str, Any]] = json.loads(EXPECTED.read_text(encoding="utf-8"))["platforms"]
    return records


def _own_record(records: list[dict[str, Any]]) -> dict[str, Any] | None:
    here = numeric_platform()
    return next((r for r in records if r["platform"] == here), None)


def _close(got: Any, want: Any, where: str = "") -> list[str]:
    """Where ``got`` differs from ``want``: reals beyond REAL_REL, anything else at all."""
    if isinstance(want, dict) and isinstance(got, dict):
        if sorted(got) != sorted(want):
            return [f"{where}: keys {sorted(set(got) ^ set(want))}"]
        return [d for k in want for d in _close(got[k], want[k], f"{where}.{k}")]
    if isinstance(want, list) and isinstance(got, list):
        if len(got) != len(want):
            return [f"{where}: length {len(got)} != {len(want)}"]
        pairs = enumerate(zip(got, want, strict=True))
        return [d for i, (g, w) in pairs for d in _close(g, w, f"{where}[{i}]")]
    if isinstance(want, float) and isinstance(got, float):
        if math.isclose(got, want, rel_tol=REAL_REL, abs_tol=REAL_ABS):
            return []
    elif got == want and type(got) is type(want):
        return []
    return [f"{where}: {got!r} != {want!r}"]


def compare_across_platforms(got: dict[str, Any], want: dict[str, Any], sim: str) -> list[str]:
    """Differences of an episode from another platform's record that are not floating-point
    noise (empty when the episode agrees)."""
    g, w = got["metrics"], want["metrics"]
    if sim == "mujoco":
        diffs = [f"{k}: {g[k]!r} != {w[k]!r}" for k in ("falls", "stalled") if g[k] != w[k]]
        if not math.isclose(g["distance_m"], w["distance_m"], rel_tol=MUJOCO_DISTANCE_REL):
            diffs.append(f"distance_m: {g['distance_m']} != {w['distance_m']}")
        return diffs
    diffs = _close(g, w, "metrics")
    return diffs + [f"array {k}" for k in DISCRETE if got["arrays"][k] != want["arrays"][k]]


def _store(stem: str, got: dict[str, Any], *, replace: bool) -> None:
    """This platform's record gets the episode; ``replace`` drops every other platform's.
    Locked: the test workers write the file one at a time."""
    with open(GOLDEN / ".lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        _store_locked(stem, got, replace=replace)


def _store_locked(stem: str, got: dict[str, Any], *, replace: bool) -> None:
    records = [] if not EXPECTED.exists() else _records()
    here = numeric_platform()
    if replace:
        records = [r for r in records if r["platform"] == here]
    own = _own_record(records)
    if own is None:
        own = {"platform": here, "episodes": {}}
        records.append(own)
    own["episodes"][stem] = got
    own["episodes"] = dict(sorted(own["episodes"].items()))
    EXPECTED.write_text(json.dumps({"platforms": records}, indent=1) + "\n")


def test_every_golden_scenario_has_a_record() -> None:
    if os.environ.get("FREEGAIT_REGENERATE_GOLDEN"):
        pytest.skip("regenerating")
    assert len(SCENARIOS) >= 12
    for record in _records():
        assert sorted(record["episodes"]) == [p.stem for p in SCENARIOS]


def test_cross_platform_comparison_sees_real_changes() -> None:
    want = _records()[0]["episodes"]["k01_hexapod_flat_tripod"]
    noisy = json.loads(json.dumps(want))
    noisy["metrics"]["distance_m"] *= 1 + 1e-12
    assert compare_across_platforms(noisy, want, "kinematic") == []
    moved = json.loads(json.dumps(want))
    moved["metrics"]["distance_m"] *= 1 + 1e-4
    assert compare_across_platforms(moved, want, "kinematic") != []
    stepped = json.loads(json.dumps(want))
    stepped["metrics"]["steps"] += 1
    stepped["arrays"]["stance"] = "0" * 64
    assert len(compare_across_platforms(stepped, want, "kinematic")) == 2
    fell = json.loads(json.dumps(want))
    fell["metrics"]["falls"] += 1
    assert compare_across_platforms(fell, want, "mujoco") == ["falls: 1 != 0"]


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_golden_episode(path: Path) -> None:
    got = fingerprint(path)
    if os.environ.get("FREEGAIT_REGENERATE_GOLDEN"):
        _store(path.stem, got, replace=True)
        return
    records = _records()
    own = _own_record(records)
    if own is not None and not os.environ.get("FREEGAIT_GOLDEN_ADD_PLATFORM"):
        want = own["episodes"][path.stem]
        assert got["metrics"] == want["metrics"]
        changed = [k for k in HASHED if got["arrays"][k] != want["arrays"][k]]
        assert not changed, f"logged arrays changed: {changed}"
        return
    sim = load_scenario(path).sim
    diffs = compare_across_platforms(got, records[0]["episodes"][path.stem], sim)
    assert not diffs, f"differs from the reference platform {records[0]['platform']}: {diffs}"
    if os.environ.get("FREEGAIT_GOLDEN_ADD_PLATFORM"):
        _store(path.stem, got, replace=False)
