"""The command line and the episode runner: outputs, summaries, and clean refusals."""

from __future__ import annotations

import argparse
import importlib.util
import io
import json
import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from freegait import cli
from freegait.episode_outputs import OUTPUT_FILES, write_outputs
from freegait.errors import ConfigError
from freegait.log import EpisodeLog
from freegait.metrics import METRIC_KEYS
from freegait.run import run_episode
from freegait.scenario import load_scenario
from freegait.terminal_progress import PlainProgress, progress_bar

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
    # The logged body path matches the metrics' distance (resampled every 5 cm) and net
    # displacement.
    from freegait.progress import resampled_length

    xy = np.vstack([log.meta["initial_body_xyz"][:2], log.body_xyz[:, :2]])
    assert metrics["distance_m"] == pytest.approx(resampled_length(xy))
    assert metrics["displacement_m"] == pytest.approx(np.hypot(*(xy[-1] - xy[0])))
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


def test_every_example_file_checks_as_its_kind(capsys: pytest.CaptureFixture[str]) -> None:
    examples = Path(__file__).resolve().parents[1] / "examples"
    kinds = {}
    for path in sorted(examples.glob("*.toml")):
        assert cli.main(["check", str(path)]) == 0, (path, capsys.readouterr().err)
        out = capsys.readouterr().out
        assert out.startswith(f"freegait: {path}: ok (")
        kinds[path.name] = out.split("ok (", 1)[1].split(" ", 1)[0]
    assert kinds["hexapod.toml"] == "robot" and kinds["custom_robot.toml"] == "hexapod,"
    assert kinds["sweep_density.toml"] == "sweep"
    assert kinds["straight.toml"] not in ("robot", "sweep")  # a scenario: "<robot>, n legs"


def test_check_reports_a_bad_robot_or_sweep_file_by_field(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = tmp_path / "robot.toml"
    robot.write_text('name = "r"\n[body]\nmass = -1\n[[legs]]\nname = "a"\n')
    assert cli.main(["check", str(robot)]) == 2
    assert _one_error_line(capsys.readouterr().err).startswith("freegait: error: robot.")
    sweep = tmp_path / "sweep.toml"
    sweep.write_text('[base]\n[[base.commands]]\nt = 0\nradius = inf\n'
                     '[axes]\n"terrain.densty" = [0.1]\n')
    assert cli.main(["check", str(sweep)]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith("freegait: error: axes.terrain.densty: 0.1: unknown field")


def _no_simulation(*args: object, **kw: object) -> None:
    raise AssertionError("simulated although --out is unusable")


@pytest.mark.parametrize("where", ["file", "under_file", "proc"])
def test_unusable_out_is_refused_before_simulating(
    where: str, short_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import freegait.run

    monkeypatch.setattr(freegait.run, "run_episode", _no_simulation)
    a_file = tmp_path / "taken"
    a_file.write_text("x")
    out = {"file": a_file, "under_file": a_file / "sub", "proc": Path("/proc/freegait")}[where]
    assert cli.main(["run", str(short_file), "--out", str(out)]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line.startswith("freegait: error: --out: ")
    assert a_file.read_text() == "x"


def test_unwritable_out_is_refused_before_simulating(
    short_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import freegait.outputs
    import freegait.run

    def denied(target: Path) -> Path:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(freegait.run, "run_episode", _no_simulation)
    monkeypatch.setattr(freegait.outputs, "temp_beside", denied)
    out = tmp_path / "new" / "out"
    assert cli.main(["run", str(short_file), "--out", str(out)]) == 2
    line = _one_error_line(capsys.readouterr().err)
    assert line == f"freegait: error: --out: cannot write into {out}: Permission denied"
    assert not (tmp_path / "new").exists()  # the directories made for the probe are gone


def test_ctrl_c_during_run_exits_130_with_one_line(
    short_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import freegait.run

    def interrupted(*args: object, **kw: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(freegait.run, "run_episode", interrupted)
    out = tmp_path / "out"
    assert cli.main(["run", str(short_file), "--out", str(out)]) == 130
    assert "interrupted" in _one_error_line(capsys.readouterr().err)
    assert not out.exists() or not list(out.iterdir())


def test_ctrl_c_mid_run_keeps_what_was_simulated(
    short_file: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    import freegait.run

    real = freegait.run.run_episode

    def ctrl_c_at_tick_50(scenario: object, **kw: object) -> object:
        def on_tick(tick: int, truth: object) -> None:
            if tick == 49:
                raise KeyboardInterrupt

        return real(scenario, on_tick=on_tick, **kw)  # type: ignore[arg-type]

    monkeypatch.setattr(freegait.run, "run_episode", ctrl_c_at_tick_50)
    out = tmp_path / "out"
    assert cli.main(["run", str(short_file), "--out", str(out)]) == 130
    captured = capsys.readouterr()
    assert "interrupted" in _one_error_line(captured.err)
    assert "outputs in" in captured.out  # the summary of what ran
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["interrupted"] is True and metrics["ticks"] == 50
    for name in OUTPUT_FILES:
        assert (out / name).is_file(), name


def test_outputs_rerun_from_any_directory_with_their_robot_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    examples = Path(__file__).resolve().parents[1] / "examples"
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "mine.toml").write_text((examples / "hexapod.toml").read_text())
    text = ('# my scenario\nduration = 1.0\n[robot]\nmodel = "robots/mine.toml"  # relative\n'
            "[[commands]]\nt = 0.0\nradius = inf\n")
    (tmp_path / "s.toml").write_text(text)
    out = tmp_path / "out"
    assert cli.main(["run", str(tmp_path / "s.toml"), "--out", str(out), "--quiet"]) == 0
    copied = (out / "scenario.toml").read_text()
    assert "# my scenario" in copied and 'model = "robot.toml"' in copied
    assert (out / "robot.toml").read_text() == (tmp_path / "robots" / "mine.toml").read_text()
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    (tmp_path / "robots" / "mine.toml").unlink()  # the original is gone: the copy is used
    assert cli.main(["run", str(out / "scenario.toml"), "--out", "again", "--quiet"]) == 0
    first = json.loads((out / "metrics.json").read_text())
    second = json.loads((elsewhere / "again" / "metrics.json").read_text())
    first.pop("wall_time_s")
    second.pop("wall_time_s")
    assert first == second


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


def test_progress_off_a_terminal_writes_no_carriage_returns(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from freegait import run

    scenario = load_scenario(SHORT)
    run_episode(scenario, progress=True)  # stderr captured: not a terminal
    assert "\r" not in capsys.readouterr().err
    run_episode(scenario, progress=False)
    assert capsys.readouterr().err == ""
    # Automatic: no bar when the episode is expected to end before the threshold.
    monkeypatch.setattr(run, "PROGRESS_AFTER_S", 1e9)
    run_episode(scenario, progress=None)
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(run, "PROGRESS_AFTER_S", 0.0)
    monkeypatch.setattr(run, "progress_bar", lambda *a, **k: progress_bar(*a, **k,
                                                                        stream=_Terminal()))
    opened: list[object] = []
    real_open = run._Progress._open
    monkeypatch.setattr(run._Progress, "_open",
                        lambda self, done: (opened.append(done), real_open(self, done)))
    run_episode(scenario, progress=None)
    assert opened == [run.PROGRESS_PROBE_TICKS]  # the bar opened once the episode proved long


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_on_a_terminal_is_a_live_bar() -> None:
    stream = _Terminal()
    bar = progress_bar(50, "kinematic sim", "tick", stream=stream)
    for _ in range(50):
        bar.update(1)
    bar.close()
    assert "tick" in stream.getvalue() and "\r" in stream.getvalue()


def test_plain_progress_prints_a_line_now_and_then() -> None:
    now = [0.0]
    stream = io.StringIO()
    bar = PlainProgress(1000, "sweep s", "episode", stream=stream, interval=40.0,
                        clock=lambda: now[0])
    for _ in range(1000):
        now[0] += 0.125  # 125 s in all (exact in binary): a line every 40 s
        bar.update(1)
    bar.close()
    lines = stream.getvalue().splitlines()
    assert lines == ["sweep s: 320/1000 episodes (32 %)", "sweep s: 640/1000 episodes (64 %)",
                     "sweep s: 960/1000 episodes (96 %)"]
    assert "\r" not in stream.getvalue()
    assert progress_bar(5, "x", "tick", stream=stream, enabled=False).update(1) is None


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


def _shape(line: str) -> str:
    """A summary line with its numbers blanked."""
    return re.sub(r"-?\d+(\.\d+)?", "#", line)


def test_readme_summary_is_what_the_code_prints(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text(encoding="utf-8")
    command = re.search(r"\(`freegait run (\S+) --out (\S+)`;", readme)
    assert command is not None
    scenario, out_name = command.groups()
    sample = readme.split("Each run prints a short summary", 1)[1].split("```text\n", 1)[1]
    sample_lines = sample.split("```", 1)[0].rstrip("\n").splitlines()
    monkeypatch.chdir(tmp_path)
    (tmp_path / "examples").mkdir()
    shutil.copy(root / scenario, tmp_path / scenario)
    assert cli.main(["run", scenario, "--out", out_name]) == 0
    printed = capsys.readouterr().out.rstrip("\n").splitlines()
    assert [_shape(x) for x in printed] == [_shape(x) for x in sample_lines]
    # Everything but the wall time is the same number, too.
    wall = re.compile(r"simulated in [\d.]+ s")
    assert [wall.sub("", x) for x in printed] == [wall.sub("", x) for x in sample_lines]


def test_readme_synopsis_lists_every_option() -> None:
    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text(encoding="utf-8")
    synopsis = readme.split("## Command line", 1)[1].split("```sh\n", 1)[1].split("```", 1)[0]
    parser = cli.parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, command in sub.choices.items():
        lines = [x for x in synopsis.splitlines() if x.startswith(f"freegait {name}")]
        assert lines, f"freegait {name} missing from the README synopsis"
        i = synopsis.splitlines().index(lines[0])
        text = lines[0]
        for follow in synopsis.splitlines()[i + 1:]:
            if not follow.startswith(" "):
                break
            text += follow
        for action in command._actions:
            for option in action.option_strings:
                if option.startswith("--") and option != "--help":
                    assert option in text, f"{option} of freegait {name} not in the synopsis"


def test_summary_says_why_the_margin_is_minus_infinity() -> None:
    """Ticks with no foot bearing (MuJoCo feet bouncing at touch-down) make the least margin
    -inf; the summary says how many and gives the mean over the others."""
    from types import SimpleNamespace

    from freegait.cli.run import format_summary

    metrics = {"sim_time_s": 1.0, "wall_time_s": 0.5, "distance_m": 0.2, "mean_speed_mps": 0.2,
               "yaw_change_rad": 0.0, "tracking_error_max_m": 0.001,
               "heading_error_max_rad": 0.01, "falls": 0, "workspace_violations": 0,
               "steps": 6, "foothold_retries": 0, "deadlock_escapes": 0, "duty_factor": 0.5,
               "stalled": False, "min_stability_margin_m": float("-inf"),
               "mean_stability_margin_m": 0.0815, "no_support_ticks": 2}
    result = SimpleNamespace(metrics=metrics, scenario=None, log=SimpleNamespace(meta={}))
    line = format_summary(result, "x", None).splitlines()[3]
    assert line == ("  falls 0, min stability margin -inf m (2 ticks with no foot bearing, as "
                    "feet bounce at touch-down; mean 0.082 m), workspace violations 0")
    metrics.update(min_stability_margin_m=0.063, no_support_ticks=0)
    line = format_summary(result, "x", None).splitlines()[3]
    assert line == "  falls 0, min stability margin 0.063 m, workspace violations 0"
