"""Robot TOML files: the hexapod example, derived references, and every kind of refusal."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from freegait.errors import ConfigError, RobotModelError
from freegait.robot import BUILTIN_ROBOTS, builtin_robot
from freegait.robot.loader import load_robot, resolve_robot, robot_from_dict

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _legs(n_side: int = 3, **extra: object) -> list[dict[str, object]]:
    xs = np.linspace(0.12, -0.12, n_side)
    yaws = np.linspace(45.0, 135.0, n_side)
    left = [{"name": f"L{k + 1}", "mount": [float(x), 0.08, 0.0], "yaw_deg": float(y)}
            for k, (x, y) in enumerate(zip(xs, yaws, strict=True))]
    right = [{"name": f"R{k + 1}", "mount": [float(x), -0.08, 0.0], "yaw_deg": -float(y)}
             for k, (x, y) in enumerate(zip(xs, yaws, strict=True))]
    legs = left + right[::-1]
    for leg in legs:
        leg.update(extra)
    return legs


def test_example_hexapod_equals_builtin() -> None:
    loaded = load_robot(EXAMPLES / "hexapod.toml")
    builtin = builtin_robot("hexapod")
    assert loaded.leg_names == builtin.leg_names
    np.testing.assert_allclose(loaded.references_in_body, builtin.references_in_body, atol=1e-12)
    np.testing.assert_allclose(loaded.leg_arrays.mount, builtin.leg_arrays.mount, atol=1e-12)
    np.testing.assert_allclose(loaded.leg_arrays.yaw, builtin.leg_arrays.yaw, atol=1e-12)
    for attr in ("radius", "z_below", "z_above"):
        np.testing.assert_allclose(getattr(loaded.workspaces, attr),
                                   getattr(builtin.workspaces, attr))
    assert loaded.total_mass == pytest.approx(builtin.total_mass)
    assert loaded == builtin  # every field of every leg, and the body


def test_default_reference_is_mount_plus_reach_along_yaw() -> None:
    data = {
        "name": "t",
        "leg_defaults": {"reach": 0.14, "standing_height": 0.11},
        "legs": _legs(),
    }
    robot = robot_from_dict(data)
    for i, leg in enumerate(data["legs"]):
        yaw = math.radians(leg["yaw_deg"])
        mx, my, _ = leg["mount"]
        expected = (mx + 0.14 * math.cos(yaw), my + 0.14 * math.sin(yaw), -0.11)
        np.testing.assert_allclose(robot.references_in_body[i], expected, atol=1e-15)
    assert robot.standing_height == pytest.approx(0.11)


def test_explicit_reference_and_per_leg_override() -> None:
    legs = _legs()
    legs[1]["reference"] = [0.0, 0.22, -0.09]
    legs[1]["workspace_radius"] = 0.04
    legs[3]["yaw"] = legs[3].pop("yaw_deg") * math.pi / 180.0
    robot = robot_from_dict({"legs": legs})
    np.testing.assert_allclose(robot.references_in_body[1], [0.0, 0.22, -0.09])
    assert robot.workspaces.radius[1] == 0.04
    assert robot.workspaces.radius[0] == 0.06
    assert robot.name == "robot"


def test_four_and_eight_legs_load() -> None:
    assert robot_from_dict({"legs": _legs(2)}).n_legs == 4
    robot = robot_from_dict({"leg_defaults": {"workspace_radius": 0.04}, "legs": _legs(4)})
    assert robot.n_legs == 8


@pytest.mark.parametrize(
    ("data", "field", "allowed"),
    [
        ({"legs": _legs(), "wheels": 4}, "robot.wheels", "leg_defaults"),
        ({"legs": _legs(), "body": {"colour": 1}}, "robot.body.colour", "mass"),
        ({"legs": _legs(), "leg_defaults": {"spring": 1.0}}, "robot.leg_defaults.spring",
         "workspace_radius"),
        ({"legs": [*_legs()[:2], {**_legs()[2], "foo": 1}, *_legs()[3:]]}, "robot.legs[2].foo",
         "reference"),
    ],
)
def test_unknown_keys_are_named_with_the_allowed_ones(data: dict, field: str, allowed: str) -> None:
    with pytest.raises(RobotModelError) as info:
        robot_from_dict(data)
    assert info.value.field == field
    assert "unknown field; allowed:" in info.value.message
    assert allowed in info.value.message


def test_leg_that_cannot_reach_the_ground_is_named() -> None:
    legs = _legs()
    legs[4]["standing_height"] = 0.30  # femur + tibia = 0.24 m: the ground is out of reach
    with pytest.raises(RobotModelError) as info:
        robot_from_dict({"legs": legs})
    assert info.value.field == "robot.legs[4].reference"
    assert "R2" in info.value.message
    assert "cannot reach" in info.value.message


def test_workspace_beyond_reach_is_named() -> None:
    legs = _legs()
    legs[0]["workspace_radius"] = 0.09  # outer wall at 0.24 m from the coxa: beyond reach
    with pytest.raises(RobotModelError) as info:
        robot_from_dict({"legs": legs})
    assert info.value.field.startswith("robot.legs[0].workspace")
    assert "L1" in info.value.message


def test_reference_outside_its_workspace_is_refused() -> None:
    legs = _legs()
    legs[2]["reference"] = [-0.12, 0.08, 0.02]  # above the mount
    with pytest.raises(RobotModelError) as info:
        robot_from_dict({"legs": legs})
    assert info.value.field == "robot.legs[2].reference"
    assert "L3" in info.value.message


@pytest.mark.parametrize(
    ("patch", "field"),
    [
        ({"yaw": 0.1}, "robot.legs[0].yaw"),  # both yaw and yaw_deg
        ({"mount": [0.1, 0.2]}, "robot.legs[0].mount"),
        ({"coxa": -0.05}, "robot.legs[0].coxa"),
        ({"femur": float("nan")}, "robot.legs[0].femur"),
        ({"q_min": [0.0, 0.0]}, "robot.legs[0].q_min"),
        ({"name": ""}, "robot.legs[0].name"),
    ],
)
def test_bad_leg_values(patch: dict, field: str) -> None:
    legs = _legs()
    legs[0].update(patch)
    with pytest.raises(RobotModelError) as info:
        robot_from_dict({"legs": legs})
    assert info.value.field == field


def test_bad_body_and_leg_count() -> None:
    with pytest.raises(RobotModelError, match=r"robot\.body\.mass"):
        robot_from_dict({"body": {"mass": 0}, "legs": _legs()})
    with pytest.raises(RobotModelError, match=r"robot\.legs"):
        robot_from_dict({"legs": _legs()[:5]})
    with pytest.raises(RobotModelError, match=r"robot\.legs"):
        robot_from_dict({"name": "none"})


def test_resolve_builtin_path_and_errors(tmp_path: Path) -> None:
    for name in BUILTIN_ROBOTS:
        assert resolve_robot(name) == builtin_robot(name)
    (tmp_path / "robots").mkdir()
    (tmp_path / "robots" / "hex.toml").write_text(
        (EXAMPLES / "hexapod.toml").read_text(), encoding="utf-8"
    )
    assert resolve_robot("robots/hex.toml", base_dir=tmp_path) == builtin_robot("hexapod")
    with pytest.raises(ConfigError) as info:
        resolve_robot("hexapodd")
    assert info.value.field == "robot.model"
    assert all(name in info.value.message for name in BUILTIN_ROBOTS)
    with pytest.raises(RobotModelError, match="no such robot file"):
        resolve_robot("missing.toml", base_dir=tmp_path)
    (tmp_path / "broken.toml").write_text("name = \n", encoding="utf-8")
    with pytest.raises(RobotModelError, match="invalid TOML"):
        load_robot(tmp_path / "broken.toml")


def test_file_name_is_the_default_robot_name(tmp_path: Path) -> None:
    text = (EXAMPLES / "hexapod.toml").read_text().replace('name = "hexapod"\n', "", 1)
    (tmp_path / "spider.toml").write_text(text, encoding="utf-8")
    assert load_robot(tmp_path / "spider.toml").name == "spider"
