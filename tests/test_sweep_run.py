"""Running sweeps: identical results across engines and workers, resuming, the summaries."""

from __future__ import annotations

import csv
import importlib.util
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from freegait import cli
from freegait.sweep import SweepInterruptedError, engines, load_sweep, run_sweep
from freegait.sweep.grid import axis_probes, expand
from freegait.sweep.store import EPISODES_FILE, META_FILE, code_hash, read_jsonl
from freegait.sweep.summary import bootstrap_median, wilson_interval
from sweep_texts import base

ROOT = Path(__file__).resolve().parents[1]

#: 4 densities x 25 terrains x 2 command lists = 200 tiny episodes (15 ticks each).
SWEEP_200 = """
name = "tiny200"
""" + base(0.3, control_dt=0.02, terrain="forbidden_cells") + """[axes]
"terrain.density" = [0.0, 0.2, 0.4, 0.5]
"terrain.seed" = { range = [0, 25] }
"commands" = [[{ t = 0, radius = inf }], [{ t = 0, radius = 0.4 }]]
[labels]
commands = ["straight", "turn"]
[success]
distance_m = 0.02
"""

#: 40 episodes, a little longer each, for the kill-and-resume test.
SWEEP_40 = base(1.0, control_dt=0.02, terrain="forbidden_cells") + """[axes]
"controller.duty_delay" = [0.0, 0.1]
"terrain.seed" = "range(20)"
[success]
distance_m = 0.05
"""


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def rows(out: Path) -> tuple[list[str], list[list[str]]]:
    with open(out / "results.csv", newline="") as fh:
        table = list(csv.reader(fh))
    return table[0], table[1:]


def without_wall_time(out: Path) -> list[list[str]]:
    header, body = rows(out)
    assert header[-1] == "wall_time_s"
    return [r[:-1] for r in body]


def test_200_episodes_same_rows_with_1_and_2_workers_and_ray(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write(tmp_path, "s.toml", SWEEP_200)
    one, two, ray_out = tmp_path / "w1", tmp_path / "w2", tmp_path / "ray"
    t0 = time.perf_counter()
    assert cli.main(["sweep", str(path), "--out", str(one), "--workers", "1"]) == 0
    t1 = time.perf_counter()
    assert cli.main(["sweep", str(path), "--out", str(two), "--workers", "2", "--quiet"]) == 0
    t2 = time.perf_counter()
    printed = capsys.readouterr().out
    assert "sweep tiny200: 200 episodes (200 run now)" in printed
    header, body = rows(one)
    assert len(body) == 200
    assert header[:7] == ["episode", "index", "terrain.density", "terrain.seed", "commands",
                          "success", "error"]
    assert "metrics.commands" in header  # the metric renamed next to the axis "commands"
    assert [r[1] for r in body] == [str(i) for i in range(200)]  # grid order
    assert [r[0] for r in body] == [e.id for e in expand(load_sweep(path))]
    assert len({r[0] for r in body}) == 200
    assert all(r[header.index("error")] == "" for r in body)
    assert without_wall_time(one) == without_wall_time(two)
    assert rows(one)[0] == rows(two)[0]

    if importlib.util.find_spec("ray") is None:
        pytest.skip("ray is not installed (pip install 'freegait[ray]')")
    code = cli.main(["sweep", str(path), "--out", str(ray_out), "--engine", "ray",
                     "--workers", "2", "--quiet"])
    t3 = time.perf_counter()
    assert code == 0, capsys.readouterr().err
    assert without_wall_time(ray_out) == without_wall_time(one)
    summaries = [json.loads((d / "summary.json").read_text()) for d in (one, two, ray_out)]
    assert summaries[0] == summaries[1] == summaries[2]
    print(f"200 episodes: 1 worker {t1 - t0:.1f} s, 2 workers {t2 - t1:.1f} s, "
          f"ray {t3 - t2:.1f} s")


def test_outputs_summary_and_plots(tmp_path: Path) -> None:
    spec = load_sweep(SWEEP_200.replace('{ range = [0, 25] }', '"range(3)"'))
    outcome = run_sweep(spec, tmp_path / "o", workers=1, progress=False)
    assert outcome.total == outcome.ran == 24
    names = sorted(p.name for p in (tmp_path / "o").iterdir())
    for expected in ("results.csv", "summary.json", "summary.md", "terrain_density.png",
                     "commands.png", "episodes.jsonl", "sweep.json", "sweep.toml"):
        assert expected in names
    assert not [n for n in names if n.endswith(".tmp")]
    summary = json.loads((tmp_path / "o/summary.json").read_text())
    assert summary["replicate_axes"] == ["terrain.seed"]
    assert summary["cell_axes"] == ["terrain.density", "commands"]
    assert len(summary["cells"]) == 8
    cell = summary["cells"][0]
    assert cell["values"] == {"terrain.density": "0.0", "commands": "straight"}
    assert cell["n"] == 3
    lo, hi = wilson_interval(cell["successes"], 3)
    assert cell["success_ci95"] == [lo, hi]
    speed = cell["metrics"]["mean_speed_mps"]
    assert speed["ci95"][0] <= speed["median"] <= speed["ci95"][1]
    md = (tmp_path / "o/summary.md").read_text()
    assert "| terrain.density | commands | n | success |" in md
    assert (tmp_path / "o/terrain_density.png").read_bytes()[:4] == b"\x89PNG"
    # Rerunning a finished sweep runs nothing and rewrites the same results.
    before = (tmp_path / "o/results.csv").read_text()
    again = run_sweep(spec, tmp_path / "o", workers=1, progress=False)
    assert again.ran == 0
    assert (tmp_path / "o/results.csv").read_text() == before


def test_another_sweep_into_the_same_directory_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    first = write(tmp_path, "a.toml", SWEEP_40.replace('"range(20)"', "[0, 1]"))
    second = write(tmp_path, "b.toml", SWEEP_40.replace('"range(20)"', "[1, 2, 3]"))
    out = tmp_path / "o"
    assert cli.main(["sweep", str(first), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    code = cli.main(["sweep", str(second), "--out", str(out), "--workers", "1", "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith("freegait: error: --out: ")
    assert "another sweep" in err[0] and "--force" in err[0]
    # --force keeps the episodes both sweeps share (seed 1) and runs the rest.
    spec = load_sweep(second)
    outcome = run_sweep(spec, out, workers=1, progress=False, force=True)
    assert outcome.total == 6 and outcome.ran == 4
    ids = [json.loads(line)["id"] for line in (out / EPISODES_FILE).read_text().splitlines()]
    assert sorted(ids) == sorted(e.id for e in expand(spec))
    # A directory holding other files is not taken over either.
    other = tmp_path / "busy"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    code = cli.main(["sweep", str(first), "--out", str(other), "--workers", "1", "--quiet"])
    assert code == 2
    assert "not a sweep directory" in capsys.readouterr().err


def test_episodes_finished_by_other_code_are_run_again(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = load_sweep(write(tmp_path, "a.toml", SWEEP_40.replace('"range(20)"', "[0, 1]")))
    out = tmp_path / "o"
    assert run_sweep(spec, out, workers=1, progress=False).ran == 4
    meta = json.loads((out / META_FILE).read_text())
    assert meta["code_hash"] == code_hash() and len(code_hash()) == 64
    # The same code resumes: nothing to run.
    assert run_sweep(spec, out, workers=1, progress=False).ran == 0
    assert "run again" not in capsys.readouterr().err
    # Episodes another version of the code finished are not passed off as this one's.
    (out / META_FILE).write_text(json.dumps({**meta, "code_hash": "0" * 64}))
    first_rows = without_wall_time(out)
    assert run_sweep(spec, out, workers=1, progress=False).ran == 4
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "4 finished episodes were run by other code" in err[0]
    assert without_wall_time(out) == first_rows  # the code is in fact the same here
    assert len(read_jsonl(out / EPISODES_FILE)) == 4


def _jsonl_lines(path: Path) -> int:
    try:
        return path.read_bytes().count(b"\n")
    except FileNotFoundError:
        return 0


@pytest.mark.parametrize("workers", [1, 2])
def test_killed_sweep_resumes_with_every_episode_once(tmp_path: Path, workers: int) -> None:
    path = write(tmp_path, "s.toml", SWEEP_40)
    out = tmp_path / "o"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.Popen(
        [sys.executable, "-m", "freegait.cli", "sweep", str(path), "--out", str(out),
         "--workers", str(workers), "--quiet"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True,
    )
    jsonl = out / EPISODES_FILE
    deadline = time.monotonic() + 120
    while _jsonl_lines(jsonl) < 8 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, proc.stderr.read().decode() if proc.stderr else ""
    os.killpg(proc.pid, signal.SIGKILL)  # the driver and its workers, mid-sweep
    proc.wait()
    done_before = len(read_jsonl(jsonl))
    assert 8 <= done_before < 40
    assert not (out / "results.csv").exists()
    # As if the kill had landed in the middle of a write: a partial last line.
    with open(jsonl, "ab") as fh:
        fh.write(b'{"id": "0123456789abcdef", "metr')

    spec = load_sweep(path)
    outcome = run_sweep(spec, out, workers=workers, progress=False)
    assert outcome.total == 40
    assert outcome.ran == 40 - done_before
    ids = [json.loads(line)["id"] for line in jsonl.read_text().splitlines()]
    assert len(ids) == len(set(ids)) == 40
    assert sorted(ids) == sorted(e.id for e in expand(spec))
    _, body = rows(out)
    assert [r[0] for r in body] == [e.id for e in expand(spec)]

    # The same rows as a sweep that was never interrupted.
    fresh = run_sweep(spec, tmp_path / "fresh", workers=workers, progress=False)
    assert fresh.ran == 40
    assert without_wall_time(out) == without_wall_time(tmp_path / "fresh")


def test_ctrl_c_keeps_finished_episodes(tmp_path: Path) -> None:
    path = write(tmp_path, "s.toml", SWEEP_40)
    out = tmp_path / "o"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.Popen(
        [sys.executable, "-m", "freegait.cli", "sweep", str(path), "--out", str(out),
         "--workers", "1", "--quiet"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        # Ctrl-C as from a terminal: a test run started in the background of a script
        # ignores SIGINT, and the child would inherit that.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 120
    while _jsonl_lines(out / EPISODES_FILE) < 3 and proc.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    text = err.decode()
    assert "interrupted;" in text and "run the same command again" in text
    assert not (out / "results.csv").exists()
    assert len(read_jsonl(out / EPISODES_FILE)) >= 3


# ---- statistics ---------------------------------------------------------------------------
def test_wilson_interval_against_closed_forms() -> None:
    # 8 of 10: the textbook Wilson 95 % interval (0.4902, 0.9433).
    lo, hi = wilson_interval(8, 10)
    assert lo == pytest.approx(0.49016, abs=1e-5)
    assert hi == pytest.approx(0.94332, abs=1e-5)
    # 0 of n: lower bound 0, upper bound z^2 / (n + z^2).
    z = 1.959963984540054
    for n in (1, 10, 30):
        lo, hi = wilson_interval(0, n)
        assert lo == 0.0
        assert hi == pytest.approx(z * z / (n + z * z), rel=1e-12)
        lo, hi = wilson_interval(n, n)
        assert hi == 1.0
        assert lo == pytest.approx(n / (n + z * z), rel=1e-12)
    # Half of 30: symmetric about 1/2, half-width z sqrt(n/4 + z^2/4) / (n + z^2).
    lo, hi = wilson_interval(15, 30)
    half = z * math.sqrt(30 / 4 + z * z / 4) / (30 + z * z)
    assert (lo, hi) == pytest.approx((0.5 - half, 0.5 + half), rel=1e-12)
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_bootstrap_interval_contains_the_median_and_is_seeded() -> None:
    x = np.random.default_rng(7).normal(0.2, 0.05, size=30)
    med, lo, hi = bootstrap_median(x, np.random.default_rng(0), 2000)
    assert med == pytest.approx(float(np.median(x)))
    assert lo < med < hi
    assert hi - lo < 0.1
    assert bootstrap_median(x, np.random.default_rng(0), 2000) == (med, lo, hi)
    # Infinite values (no foot on the ground) do not break it.
    y = np.r_[x, -np.inf]
    med, lo, hi = bootstrap_median(y, np.random.default_rng(1), 500)
    assert lo <= med <= hi


#: 100 x 100 x 100 = 10^6 grid points, each value valid on its own.
SPEEDS = ", ".join(repr(0.05 + 0.001 * i) for i in range(100))
SWEEP_MILLION = base(0.1, terrain="rough") + f"""[axes]
"terrain.seed" = {{ range = 100 }}
"controller.speed" = {{ values = [{SPEEDS}] }}
"initial.seed" = {{ range = 100 }}
"""


def test_a_million_points_start_after_checking_each_axis_value_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import freegait.scenario as scenarios

    spec = load_sweep(SWEEP_MILLION)
    assert spec.n_episodes == 10**6
    built: list[int] = []
    real_build = scenarios.scenario_from_dict

    def counting(*args: object, **kw: object) -> object:
        built.append(1)
        return real_build(*args, **kw)  # type: ignore[arg-type]

    started: list[int] = []

    def first_episode(task: tuple[str, object]) -> dict[str, object]:
        started.append(len(built))
        raise KeyboardInterrupt

    monkeypatch.setattr(scenarios, "scenario_from_dict", counting)
    monkeypatch.setattr(engines, "run_task", first_episode)
    with pytest.raises(SweepInterruptedError) as info:
        run_sweep(spec, tmp_path / "big", workers=1, progress=False)
    # Each of the 300 axis values once (the all-first point shared by the three axes), then
    # the first episode's own scenario: not 10^6 checks.
    assert len(axis_probes(spec)) == 3 * 100 - 2
    assert started == [298 + 1]
    assert info.value.total == 10**6 and info.value.done == 0


def test_a_bad_combination_of_good_values_is_an_episode_error(tmp_path: Path) -> None:
    text = base() + """[axes]
duration = [0.1, 0.005]
control_dt = [0.001, 0.01]
"""
    spec = load_sweep(text)
    # Each value is fine with the other axis's first; only 0.01 s ticks in 0.005 s are not.
    assert [p.values(spec.axes) for p in axis_probes(spec)] == [
        (0.1, 0.001), (0.1, 0.01), (0.005, 0.001)]
    outcome = run_sweep(spec, tmp_path / "s", workers=1, progress=False)
    assert outcome.total == 4 and outcome.errors == 1
    records = read_jsonl(tmp_path / "s" / EPISODES_FILE)
    bad = [r for r in records.values() if r["error"]]
    assert [r["point"] for r in bad] == [{"duration": "0.005", "control_dt": "0.01"}]
    assert "axes.control_dt" in bad[0]["error"] and "must not exceed duration" in bad[0]["error"]
    assert bad[0]["metrics"] is None
