"""``freegait robot inspect`` and ``freegait robot export``."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from freegait.cli import main
from freegait.robot import builtin_robot
from freegait.robot.imported import load_description


def test_inspect_prints_legs_stance_and_writes_the_top_view(tmp_path, capsys, phantomx_urdf):
    png = tmp_path / "top.png"
    assert main(["robot", "inspect", str(phantomx_urdf), "--png", str(png)]) == 0
    out = capsys.readouterr().out
    assert "legs in ring order: rf lf lm lr rr rm" in out
    assert "joints j_c1_rf, j_thigh_rf, j_tibia_rf" in out
    assert "foot: far end of mesh tibia_l_coll on link tibia_rf" in out
    assert "stance (chosen from reach and limits): standing height" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_export_then_import_gives_the_same_kinematics(tmp_path, capsys):
    out = tmp_path / "quadruped.urdf"
    assert main(["robot", "export", "quadruped", "--urdf", str(out)]) == 0
    robot, back = builtin_robot("quadruped"), load_description(out)
    q = 0.5 * (robot.leg_arrays.q_min + robot.leg_arrays.q_max)
    np.testing.assert_allclose(back.fk(q), robot.fk(q), atol=1e-9)


def test_export_of_an_unknown_robot_writes_nothing(tmp_path, capsys):
    out = tmp_path / "x.urdf"
    assert main(["robot", "export", "spider", "--urdf", str(out)]) == 2
    assert "robot.model: unknown robot 'spider'" in capsys.readouterr().err
    assert not out.exists()
