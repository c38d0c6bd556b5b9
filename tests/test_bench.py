"""freegait bench: the JSON document's structure, and figures that are positive and finite.
No timed assertions: timings depend on the machine."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np

from freegait import bench, cli


def _positive(x: object) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x) and x > 0


def test_quick_bench_writes_json(tmp_path: Path, capsys) -> None:
    path = tmp_path / "b" / "bench.json"
    assert cli.main(["bench", "--quick", "--json", str(path)]) == 0
    out = capsys.readouterr().out
    assert "controller" in out and "real time" in out
    doc = json.loads(path.read_text())
    assert doc["quick"] is True
    m = doc["machine"]
    assert m["cores"] >= 1 and m["cpu"] and m["python"] and m["numpy"]
    b = doc["benchmarks"]
    assert list(b) == list(bench.BENCHMARKS)
    c = b["controller"]
    assert all(_positive(c[k]) for k in ("median_us", "p10_us", "p90_us"))
    assert c["p10_us"] <= c["median_us"] <= c["p90_us"]
    k = b["kinematic"]
    assert all(_positive(k[x]) for x in ("ticks_per_s", "real_time_factor", "wall_time_s"))
    assert _positive(k["sim_cost_per_tick"]["median_us"])
    assert 0 < k["controller_share"] < 1
    j = b["mujoco"]
    if importlib.util.find_spec("mujoco") is None:
        assert "skipped" in j
    else:
        assert _positive(j["real_time_factor"])
        assert 0 < j["controller_share"] < 1
        assert 0 < j["controller_share"] + j["physics_share"] <= 1


def test_registry_is_the_extension_point(monkeypatch) -> None:
    monkeypatch.setitem(bench.BENCHMARKS, "extra", lambda cfg: {"quick": cfg.quick})
    doc = bench.run_benchmarks(bench.BenchConfig.make(quick=True), names=["extra"])
    assert doc["benchmarks"] == {"extra": {"quick": True}}
    assert "extra" in bench.format_results(doc)


def test_random_commands_are_seeded_and_sudden() -> None:
    a = bench.random_commands(np.random.default_rng(3), 30.0)
    b = bench.random_commands(np.random.default_rng(3), 30.0)
    assert a == b
    gaps = np.diff([c["t"] for c in a])
    assert np.all(gaps >= 0.5 - 1e-3) and np.all(gaps <= 2.0 + 1e-3)
    assert a[0]["t"] == 0.0
