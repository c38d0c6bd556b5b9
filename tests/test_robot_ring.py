"""Ring order from geometry for every robot source: legs listed otherwise are reordered
(once, on stderr, names kept); a file already in ring order is unchanged; ambiguous rings
are refused."""

from __future__ import annotations

import numpy as np
import pytest

from freegait.errors import RobotModelError
from freegait.robot import builtin_robot
from freegait.robot.loader import robot_from_dict
from freegait.robot.ring import ring_order

HEXAPOD_LEGS = {  # name: (mount, yaw_deg), as in examples/hexapod.toml
    "L1": ([0.12, 0.08, 0.0], 45.0), "L2": ([0.0, 0.08, 0.0], 90.0),
    "L3": ([-0.12, 0.08, 0.0], 135.0), "R3": ([-0.12, -0.08, 0.0], -135.0),
    "R2": ([0.0, -0.08, 0.0], -90.0), "R1": ([0.12, -0.08, 0.0], -45.0),
}


def _robot(order: list[str]):
    legs = [{"name": n, "mount": HEXAPOD_LEGS[n][0], "yaw_deg": HEXAPOD_LEGS[n][1]}
            for n in order]
    return robot_from_dict({"name": "hexapod", "leg_defaults": {"femur": 0.10},
                            "legs": legs})


def test_toml_in_ring_order_is_unchanged(capsys):
    robot = _robot(["L1", "L2", "L3", "R3", "R2", "R1"])
    assert robot == builtin_robot("hexapod")
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("order", [["L2", "L3", "R3", "R2", "R1", "L1"],
                                   ["L1", "R1", "R2", "R3", "L3", "L2"]])
def test_rotated_or_reversed_ring_is_kept(order, capsys):
    assert _robot(order).leg_names == tuple(order)
    assert capsys.readouterr().err == ""


def test_new_users_order_is_reordered_and_said_once(capsys):
    robot = _robot(["L1", "R1", "L2", "R2", "L3", "R3"])
    assert robot.leg_names == ("L1", "L2", "L3", "R3", "R2", "R1")
    np.testing.assert_array_equal(robot.references_in_body,
                                  builtin_robot("hexapod").references_in_body)
    assert capsys.readouterr().err == (
        "freegait: robot hexapod: legs L1 R1 L2 R2 L3 R3 are not in ring order; using "
        "L1 L2 L3 R3 R2 R1 (around the body by their mounts)\n")


# Mounts about a centroid at the origin, a and b on one ray from it (d and e on another).
COLLINEAR = {"a": [0.1, 0.1, 0.0], "b": [0.2, 0.2, 0.0], "c": [-0.1, 0.1, 0.0],
             "d": [-0.2, -0.2, 0.0], "e": [-0.1, -0.1, 0.0], "f": [0.1, -0.1, 0.0]}


def test_ambiguous_ring_is_refused():
    with pytest.raises(RobotModelError) as info:
        ring_order(list(COLLINEAR), np.array(list(COLLINEAR.values())))
    assert str(info.value) == (
        "legs.b: mount at the same angle about the body centre as leg a (45.0 deg); the "
        "order of legs around the body is ambiguous")


def test_ambiguous_ring_in_a_file_names_the_leg():
    legs = [{"name": n, "mount": m, "yaw_deg": 0.0} for n, m in COLLINEAR.items()]
    with pytest.raises(RobotModelError) as info:
        robot_from_dict({"name": "x", "legs": legs})
    assert str(info.value) == (
        "robot.legs[1]: leg b: mount at the same angle about the body centre as leg a "
        "(45.0 deg); "
        "the order of legs around the body is ambiguous")
