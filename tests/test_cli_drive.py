"""``freegait drive``: bad input is refused with one line and exit code 2, before anything
runs; the live session itself is tested in test_live_core and test_live_web."""

from __future__ import annotations

import pytest

from freegait.cli import main
from freegait.cli.drive import DEFAULT_SCENARIO, drive_scenario


@pytest.mark.parametrize(("argv", "field"), [
    (["drive", "--web", "--record", "/proc/freegait"], "--record"),
    (["drive", "--web", "--port", "70000"], "--port"),
    (["drive", "--web", "--rate", "0"], "--rate"),
    (["drive", "--web", "missing.toml"], "scenario"),
])
def test_bad_input_is_one_line_and_exit_2(argv, field, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"freegait: error: {field}")


def test_record_into_a_file_is_refused(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("x")
    assert main(["drive", "--web", "--record", str(target)]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_the_desktop_viewer_needs_a_display(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    assert main(["drive"]) == 2
    assert "--web" in capsys.readouterr().err


def test_drive_scenario_takes_the_simulator_asked_for(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(DEFAULT_SCENARIO)
    assert drive_scenario(str(path), "kinematic").sim == "kinematic"
    mujoco = drive_scenario(str(path), "mujoco")
    assert mujoco.sim == "mujoco" and mujoco.terrain_kind == "rough"
    assert 'sim = "mujoco"' in mujoco.source  # what a recording starts from
