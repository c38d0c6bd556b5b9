"""The command line and the episode runner: outputs, summaries, and clean refusals."""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import numpy as np
import pytest

from freegait import cli
from freegait.errors import ConfigError
from freegait.log import EpisodeLog
from freegait.metrics import METRIC_KEYS
from freegait.run import OUTPUT_FILES, run_episode, write_outputs
from freegait.scenario import load_scenario

SHORT = """
duration = 2.0
seed = 3
[initial]
feet = "random"
[[commands]]
t = 0.0
radius = inf
[[commands]]
t = 1.2
radius = 0.5
"""


@pytest.fixture()
def short_file(tmp_path: Path) -> Path:
    path = tmp_path / "short.toml"
    path.write_text(SHORT, encoding="utf-8")
    return path


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err
    assert lines[0].startswith("freegait: error: ")
    return lines[0]


def test_run_writes_every_output(short_file: Path, tmp_path: Path,
                                 capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert cli.main(["run", str(short_file), "--out", str(out)]) == 0
    for name in OUTPUT_FILES:
        assert (out / name).is_file(), name
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary leftovers
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(METRIC_KEYS) <= set(metrics)
    assert metrics["ticks"] == 200
    assert metrics["sim_time_s"] == pytest.approx(2.0)
    assert (out / "scenario.toml").read_text() == SHORT
    log = EpisodeLog.load(out / "log.npz")
    assert log.n_ticks == 200
    assert list(np.unique(log.command_index)) == [0, 1]
    assert log.meta["leg_names"] == ["L1", "L2", "L3", "R3", "R2", "R1"]
    # The logged body path matches the metrics' distance.
    xy = np.vstack([log.meta["initial_body_xyz"][:2], log.body_xyz[:, :2]])
    assert metrics["distance_m"] == pytest.approx(np.sum(np.hypot(*np.diff(xy, axis=0).T)))
    text = capsys.readouterr().out
    assert "distance" in text and "falls" in text and "stalled" in text and str(out) in text


def test_quiet_prints_nothing(short_file: Path, tmp_path: Path,
                              capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["run", str(short_file), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


BAD = [
    ("[[commands]]\nt = 0\nradius = inf\nvx = 1\n", "commands[0].radius"),
    ("speed = 1\n[[commands]]\nt = 0\nradius = inf\n", "speed"),
    ("[controller]\nspeed = -1\n[[commands]]\nt = 0\nradius = inf\n", "controller.speed"),
    ('[terrain]\nkind = "ice"\n[[commands]]\nt = 0\nradius = inf\n', "terrain.kind"),
    ("duration = nan\n[[commands]]\nt = 0\nradius = inf\n", "duration"),
    ('[robot]\nmodel = "none.toml"\n[[commands]]\nt = 0\nradius = inf\n', "robot.model"),
    ("[initial]\nfeet = [[1, 1, 1], [1, 1, 1], [1, 1, 1], [1, 1, 1], [1, 1, 1], [1, 1, 1]]\n"
     "[[commands]]\nt = 0\nradius = inf\n", "initial.feet[0]"),
    ("duration = [\n", "scenario"),
]


@pytest.mark.parametrize(("text", "field"), BAD)
@pytest.mark.parametrize("command", ["run", "check"])
def test_bad_input_exits_2_with_one_line(
    text: str, field: str, command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    argv = [command, str(path)] + (["--out", str(out)] if command == "run" else [])
    assert cli.main(argv) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith(f"freegait: error: {field}: ")
    assert not out.exists()


def test_missing_file_and_usage_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["run", str(tmp_path / "none.toml"), "--out", str(tmp_path / "o")]) == 2
    assert "no such file" in _one_error_line(capsys.readouterr().err)
    assert not (tmp_path / "o").exists()
    assert cli.main(["check", str(tmp_path / "none.toml")]) == 2
    capsys.readouterr()
    assert cli.main([]) == 2
    assert cli.main(["run", "x.toml"]) == 2  # --out missing
    assert cli.main(["fly"]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_video_needs_mujoco(short_file: Path, tmp_path: Path,
                            capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["run", str(short_file), "--out", str(tmp_path / "o"), "--video"]) == 2
    assert "--video" in _one_error_line(capsys.readouterr().err)
    assert not (tmp_path / "o").exists()


def test_check_and_robots(short_file: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["check", str(short_file)]) == 0
    assert "ok" in capsys.readouterr().out
    assert cli.main(["robots"]) == 0
    listing = capsys.readouterr().out
    for name in ("hexapod", "octopod", "quadruped"):
        assert name in listing


def test_example_scenarios_check(capsys: pytest.CaptureFixture[str]) -> None:
    examples = Path(__file__).resolve().parents[1] / "examples"
    for path in examples.glob("*.toml"):
        if "[[commands]]" in path.read_text():
            assert cli.main(["check", str(path)]) == 0, path


def test_demo_kinematic(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "demo"
    assert cli.main(["demo", "--out", str(out), "--kinematic", "--quiet"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["falls"] == 0
    assert metrics["distance_m"] > 0.5
    assert metrics["commands"] == 6
    assert metrics["yaw_change_rad"] != 0.0


def test_same_seed_same_metrics() -> None:
    scenario = load_scenario(SHORT)
    a = run_episode(scenario, progress=False).metrics
    b = run_episode(scenario, progress=False).metrics
    a.pop("wall_time_s")
    b.pop("wall_time_s")
    assert a == b


def test_log_follows_the_loop() -> None:
    scenario = load_scenario(SHORT)
    result = run_episode(scenario, progress=False)
    log = result.log
    assert log.n_ticks == scenario.n_ticks
    np.testing.assert_allclose(log.time, 0.01 * np.arange(1, 201))
    # The command in force at each tick is the one the schedule gives at its start time.
    expected = [scenario.schedule.index_at(t - 0.01 + 1e-12) for t in log.time]
    np.testing.assert_array_equal(log.command_index, expected)
    assert np.all(np.diff(log.steps) >= 0)
    assert log.stance.shape == (200, 6)
    assert result.metrics["ticks"] == 200


def test_progress_bar_on_stderr(capsys: pytest.CaptureFixture[str]) -> None:
    scenario = load_scenario(SHORT)
    run_episode(scenario, progress=True)
    assert "tick" in capsys.readouterr().err
    run_episode(scenario, progress=False)
    assert capsys.readouterr().err == ""
    run_episode(scenario, progress=None)  # 2 s of kinematic simulation is far below 3 s
    assert capsys.readouterr().err == ""


def test_failed_write_leaves_no_outputs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    result = run_episode(load_scenario(SHORT), progress=False)
    from freegait import plots

    def broken(*args: object, **kwargs: object) -> None:
        raise RuntimeError("disk full")

    monkeypatch.setattr(plots, "margin_plot", broken)
    out = tmp_path / "out"
    with pytest.raises(RuntimeError, match="disk full"):
        write_outputs(result, out)
    assert list(out.iterdir()) == []  # neither final names nor temporaries


def test_json_has_no_bare_infinity(tmp_path: Path) -> None:
    result = run_episode(load_scenario(SHORT), progress=False)
    result.metrics["min_stability_margin_m"] = -math.inf
    write_outputs(result, tmp_path)
    text = (tmp_path / "metrics.json").read_text()
    assert "Infinity" not in text
    assert json.loads(text)["min_stability_margin_m"] == "-inf"


def test_video_requires_mujoco_scenario() -> None:
    with pytest.raises(ConfigError, match="video"):
        run_episode(load_scenario(SHORT), out_dir="unused", video=True)


def test_readme_python_examples_run(monkeypatch: pytest.MonkeyPatch) -> None:
    root = Path(__file__).resolve().parents[1]
    monkeypatch.chdir(root)
    readme = (root / "README.md").read_text(encoding="utf-8")
    blocks = [b.split("```", 1)[0] for b in readme.split("```python\n")[1:]]
    assert len(blocks) == 2
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})


def test_demo_falls_back_to_kinematic_with_a_notice(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from freegait import scenario as scenarios

    short = scenarios.demo_scenario_text().replace("duration = 22.0", "duration = 1.0", 1)
    assert short != scenarios.demo_scenario_text()
    monkeypatch.setattr(scenarios, "demo_scenario_text", lambda: short)
    monkeypatch.setattr(cli.demo, "mujoco_available", lambda: False)
    out = tmp_path / "demo"
    assert cli.main(["demo", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "MuJoCo is not installed" in captured.err
    assert "kinematic simulator" in captured.out
    assert (out / "scenario.toml").read_text() == short
    assert not (out / "video.mp4").exists()


@pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="needs mujoco")
def test_run_mujoco_with_video(tmp_path: Path) -> None:
    path = tmp_path / "mj.toml"
    path.write_text('duration = 0.5\nsim = "mujoco"\n[mujoco]\nsettle_time = 0.2\n'
                    "[[commands]]\nt = 0.0\nradius = inf\n", encoding="utf-8")
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out), "--video", "--quiet"]) == 0
    for name in (*OUTPUT_FILES, "video.mp4", "poster.png"):
        assert (out / name).is_file(), name
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["ticks"] == 50
    assert not [p for p in out.iterdir() if p.name.startswith(".")]
