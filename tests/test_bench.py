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
    assert _positive(k["ticks_per_cpu_s"]) and 0 < k["log_share"] < 1
    j = b["mujoco"]
    if importlib.util.find_spec("mujoco") is None:
        assert "skipped" in j
    else:
        assert _positive(j["real_time_factor"])
        assert 0 < j["controller_share"] < 1
        assert 0 < j["controller_share"] + j["physics_share"] <= 1
        # The bare replay does the physics of the loop and nothing else.
        assert 0 < j["loop_over_physics"] == j["physics_only_wall_time_s"] / j["wall_time_s"]
        assert j["physics_only_real_time_factor"] > j["real_time_factor"]
        assert doc["mujoco_loop_over_physics"] == j["loop_over_physics"]
        assert doc["mujoco_real_time_factor"] == j["real_time_factor"]
        r = b["render"]
        assert r["frames"] == 25 and (r["width"], r["height"]) == (640, 360)
        assert doc["render_fps"] == r["frames_per_s"] > 0
    for key in ("controller_us_median", "kinematic_ticks_per_s", "mujoco_real_time_factor",
                "mujoco_physics_only_real_time_factor", "render_fps", "sweep_speedup_2_workers",
                "mujoco_loop_over_physics", "log_bytes_per_sim_min",
                "peak_memory_bytes_per_sim_min"):
        assert key in doc
    assert doc["controller_us_median"] == c["median_us"]
    assert doc["kinematic_ticks_per_s"] == k["ticks_per_s"]
    mem = b["memory"]
    assert mem["log_file_bytes_per_min"] > 0 and mem["peak_rss_bytes"][0] > 0
    # The log of 0.15 simulated minutes has 0.15 * 6000 ticks of arrays.
    assert mem["log_array_bytes_per_min"] > 6000 * 8


def test_bare_physics_replays_the_same_run() -> None:
    # The replay of the recorded servo targets ends in the state the loop ended in: same
    # model, same run, only the controller and the bookkeeping left out.
    if importlib.util.find_spec("mujoco") is None:
        return
    ep = bench.timed_episode("mujoco", 0.3, 0)
    assert ep.controls is not None and ep.controls.shape[0] == ep.ticks
    assert np.all(np.isfinite(ep.controls))
    wall, cpu, qpos = bench.bare_physics(0.3, 0, ep.controls)
    assert wall > 0 and cpu > 0
    np.testing.assert_array_equal(qpos, ep.final_qpos)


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


def test_memory_benchmark_child_reports_its_own_peak_not_its_parents() -> None:
    import subprocess
    import sys

    import numpy as np

    held = np.ones(200_000_000 // 8)  # this process: >= 200 MB resident
    held[::512] = 2.0
    code = "from freegait.bench_memory import _peak_resident_bytes as p; print(p())"
    child = int(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                               check=True).stdout)
    assert 1_000_000 < child < 150_000_000
    assert held.sum() > 0
