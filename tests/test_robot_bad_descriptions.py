"""Bad robot descriptions: one line naming the link or joint and what was expected, exit
code 2, nothing written."""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip("mujoco")

from freegait.cli import main
from robot_urdf import hexapod_urdf

NO_LEGS = ('<robot name="x"><link name="body"><inertial><mass value="1"/><inertia ixx="1e-3" '
           'iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>')

CASES = {
    "malformed": (
        '<robot name="x">\n<link name="body">\n</robot>\n',
        "robot.model: malformed.urdf is not well-formed XML: mismatched tag: line 3, column 2",
    ),
    "nolegs": (
        NO_LEGS,
        "robot.model: no legs found in nolegs.urdf: no chain of joints hangs from the body "
        "link 'body'",
    ),
    "two": (
        hexapod_urdf(joints=("revolute",) * 2),
        "robot.legs.L1: the chain body -> L1_link1 -> L1_link2 -> L1_foot has 2 actuated "
        "joints (L1_j1, L1_j2); a leg needs exactly 3 revolute joints (coxa, femur, tibia)",
    ),
    "four": (
        hexapod_urdf(joints=("revolute",) * 4),
        "robot.legs.L1: the chain body -> L1_link1 -> L1_link2 -> L1_link3 -> L1_link4 -> "
        "L1_foot has 4 actuated joints (L1_j1, L1_j2, L1_j3, L1_j4); a leg needs exactly 3 "
        "revolute joints (coxa, femur, tibia)",
    ),
    "prismatic": (
        hexapod_urdf(joints=("revolute", "prismatic", "revolute")),
        "robot.legs.L1.L1_j2: joint 'L1_j2' is prismatic; a leg's joints must be revolute",
    ),
    "continuous": (
        hexapod_urdf(joints=("continuous", "revolute", "revolute")),
        "robot.legs.L1.L1_j1: joint 'L1_j1' is continuous (no limits); a leg's joints must "
        "be revolute with limits",
    ),
    "empty_range": (
        hexapod_urdf().replace('lower="-1.0" upper="1.0"', 'lower="0.3" upper="0.3"', 1),
        "robot.legs.L1.L1_j1: joint 'L1_j1' has an empty range (lower 0.3 >= upper 0.3); "
        "a leg's joints need lower < upper",
    ),
    "short": (
        hexapod_urdf(femur=0.01, tibia=0.01, body_height=0.3),
        "robot.legs.L1: the foot reaches at most 0.019 m below the body frame, but the ground "
        "must be 0.156 m below it (body underside 0.150 m down plus 0.3 leg lengths): the "
        "leg cannot reach the ground",
    ),
    "xacro": (
        hexapod_urdf().replace('<robot name="testbot">', '<robot name="testbot" '
                               'xmlns:xacro="http://www.ros.org/wiki/xacro"><xacro:property '
                               'name="femur" value="0.08"/>', 1),
        "robot.model: xacro.urdf holds xacro macros (<xacro:property>); expand it to URDF "
        "first (xacro xacro.urdf > expanded.urdf)",
    ),
    "odd": (
        hexapod_urdf(n_legs=5),
        "robot.model: odd.urdf has 5 legs (L1, L2, L3, L4, L5); need an even number of legs "
        ">= 4",
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_description_exits_2_with_one_line_and_writes_nothing(case, tmp_path, capsys):
    text, message = CASES[case]
    path = tmp_path / f"{case}.urdf"
    path.write_text(text)
    out = tmp_path / "out"
    out.mkdir()
    png = out / "top.png"
    assert main(["robot", "inspect", str(path), "--png", str(png)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1] == f"freegait: error: {message}"
    assert not any(line.startswith("freegait: error") for line in err[:-1])
    assert list(out.iterdir()) == []


def test_a_xacro_file_is_refused_with_how_to_expand_it(tmp_path, capsys):
    path = tmp_path / "hexapod.urdf.xacro"
    path.write_text(hexapod_urdf())
    assert main(["robot", "inspect", str(path), "--png", str(tmp_path / "top.png")]) == 2
    assert capsys.readouterr().err.strip().splitlines()[-1] == (
        "freegait: error: robot.model: hexapod.urdf.xacro is a xacro file; expand it to URDF "
        "first (xacro hexapod.urdf.xacro > hexapod.urdf)")
    assert not (tmp_path / "top.png").exists()


def test_bad_description_in_a_scenario_is_bad_input(tmp_path, capsys):
    robot = tmp_path / "odd.urdf"
    robot.write_text(CASES["odd"][0])
    scenario = tmp_path / "s.toml"
    scenario.write_text('[robot]\nmodel = "odd.urdf"\n[[commands]]\nt = 0.0\nradius = inf\n')
    assert main(["run", str(scenario), "--out", str(tmp_path / "run")]) == 2
    assert capsys.readouterr().err.strip().endswith(CASES["odd"][1])
    assert not (tmp_path / "run").exists()


def test_mjcf_that_is_not_mjcf_is_refused(tmp_path, capsys):
    path = tmp_path / "robot.xml"
    path.write_text("<robot name='x'/>")
    assert main(["robot", "inspect", str(path), "--png", str(tmp_path / "t.png")]) == 2
    assert capsys.readouterr().err.strip() == (
        "freegait: error: robot.model: robot.xml: root element <robot>, expected <mujoco> "
        "(MJCF)")


def test_mjcf_that_mujoco_cannot_compile_exits_2_with_its_reason(tmp_path, capsys):
    """A geom with no length (a capsule from a point to itself): MuJoCo's own reason, one
    line, exit 2, no traceback, nothing written."""
    mjcf = (Path(__file__).parents[1] / "examples/mjcf_hexapod.xml").read_text()
    bad = mjcf.replace('fromto="0 0 0 0.04 0 0"', 'fromto="0 0 0 0 0 0"', 1)
    path = tmp_path / "bad.xml"
    path.write_text(bad)
    png = tmp_path / "top.png"
    assert main(["robot", "inspect", str(path), "--png", str(png)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["freegait: error: robot.model: bad.xml: MuJoCo cannot compile it: "
                   "Error: fromto points too close in geom Element name '', id 1, line 14"]
    assert not png.exists()


def test_mujoco_warnings_are_one_line_each_and_no_log_file(tmp_path, monkeypatch, capsys):
    """MuJoCo's own warning about the file (equal joint limits) is printed as a freegait
    warning line, and no MUJOCO_LOG.TXT appears in the working directory."""
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "empty_range.urdf"
    path.write_text(CASES["empty_range"][0])
    assert main(["robot", "inspect", str(path), "--png", str(tmp_path / "top.png")]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        "freegait: warning: empty_range.urdf: MuJoCo: joint 'L1_j1' has equal lower and upper "
        "limits, limit ignored",
        f"freegait: error: {CASES['empty_range'][1]}",
    ]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["empty_range.urdf"]
