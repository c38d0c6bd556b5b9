"""The field readers shared by every file format."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from freegait import validation as v
from freegait.errors import ConfigError, ScenarioError


def test_join_builds_field_paths() -> None:
    assert v.join("", "duration") == "duration"
    assert v.join("commands", 2) == "commands[2]"
    assert v.join(v.join("commands", 2), "radius") == "commands[2].radius"


@pytest.mark.parametrize(
    ("value", "kw", "message"),
    [
        ("x", {}, "f: must be a number, got 'x'"),
        (True, {}, "f: must be a number, got True"),
        (math.nan, {}, "f: must be a number, got nan"),
        (math.inf, {}, "f: must be finite, got inf"),
        (-1, {"lo": 0, "lo_open": True}, "f: must be > 0, got -1"),
        ("a", {"lo": 0}, "f: must be a number >= 0, got 'a'"),
        (1.0, {"lo": 0, "hi": 1, "hi_open": True}, "f: must be a finite number in [0, 1), got 1.0"),
        (math.inf, {"lo": 0, "hi": 1}, "f: must be a finite number in [0, 1], got inf"),
        (2, {"hi": 1, "unit": "s"}, "f: must be <= 1 s, got 2"),
    ],
)
def test_real_refuses_with_the_bounds(value: object, kw: dict, message: str) -> None:
    with pytest.raises(ConfigError) as info:
        v.real(value, "f", **kw)
    assert str(info.value) == message


def test_real_accepts_inside_and_infinity_when_asked() -> None:
    assert v.real(3, "f") == 3.0 and isinstance(v.real(3, "f"), float)
    assert v.real(0.0, "f", lo=0) == 0.0
    assert v.real(math.inf, "f", finite=False, lo=0) == math.inf
    assert v.real(-math.inf, "f", finite=False) == -math.inf


def test_integer_boolean_text_choice() -> None:
    assert v.integer(4, "n", lo=0) == 4
    for bad in (True, 1.5, "3"):
        with pytest.raises(ConfigError, match="n: must be an integer >= 0"):
            v.integer(bad, "n", lo=0)
    with pytest.raises(ConfigError, match=r"n: must be an integer in \[1, 3\], got 4"):
        v.integer(4, "n", lo=1, hi=3)
    assert v.boolean(False, "b") is False
    with pytest.raises(ConfigError, match="b: must be true or false, got 1"):
        v.boolean(1, "b")
    with pytest.raises(ConfigError, match="s: must be a non-empty string"):
        v.text("", "s")
    assert v.choice("a", "c", ("a", "b")) == "a"
    with pytest.raises(ConfigError, match="c: must be one of a, b, got 'z'"):
        v.choice("z", "c", ("a", "b"))


def test_vector_names_the_element() -> None:
    assert v.vector([1, 2, 3], "p", 3) == (1.0, 2.0, 3.0)
    with pytest.raises(ConfigError, match="p: must be a list of 3 numbers"):
        v.vector([1, 2], "p", 3)
    with pytest.raises(ConfigError, match=r"p\[1\]: must be a number"):
        v.vector([1, "y", 3], "p", 3)


def test_unknown_keys_list_the_allowed_ones_and_error_type_is_kept() -> None:
    with pytest.raises(ScenarioError) as info:
        v.Fields({"a": 1, "colour": 2}, "robot", ("a", "b"), error=ScenarioError)
    assert info.value.field == "robot.colour"
    assert info.value.message == "unknown field; allowed: a, b"


def test_reject_nan_walks_tables_and_lists() -> None:
    with pytest.raises(ConfigError) as info:
        v.reject_nan({"a": [{"b": 1.0}, {"b": math.nan}]}, "")
    assert info.value.field == "a[1].b"


def test_angles_in_rad_or_deg_and_out_of_range_hint() -> None:
    f = v.Fields({"crab": 0.5}, "commands[0]")
    assert f.angle("crab", 0.0) == 0.5
    f = v.Fields({"crab_deg": 90}, "commands[0]")
    assert f.angle("crab", 0.0) == pytest.approx(math.pi / 2)
    with pytest.raises(ConfigError) as info:
        v.Fields({"crab": 90}, "commands[0]").angle("crab", 0.0)
    assert info.value.field == "commands[0].crab"
    assert "[-2 pi, 2 pi]" in info.value.message and "crab_deg = 90" in info.value.message
    assert v.angle_value(-2 * math.pi, "a") == -2 * math.pi
    with pytest.raises(ConfigError, match=r"commands\.crab_deg: give either"):
        v.Fields({"crab": 1, "crab_deg": 1}, "commands").angle("crab", 0.0)
    with pytest.raises(ConfigError, match=r"yaw_deg: must be a finite number in \[-360, 360\]"):
        v.Fields({"yaw_deg": 400}, "").angle("yaw")


def test_required_field_and_hint() -> None:
    with pytest.raises(ConfigError, match=r"commands\[0\].t: missing; give t"):
        v.Fields({}, "commands[0]").get("t", v.Fields.REQUIRED, hint="give t")


def test_read_toml_errors(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="scenario: no such file"):
        v.read_toml(tmp_path / "none.toml", "scenario")
    with pytest.raises(ConfigError, match="scenario: is a directory"):
        v.read_toml(tmp_path, "scenario")
    bad = tmp_path / "bad.toml"
    bad.write_text("a = = 1\n")
    with pytest.raises(ConfigError, match="scenario: invalid TOML in"):
        v.read_toml(bad, "scenario")
    good = tmp_path / "good.toml"
    good.write_text("a = 1\n")
    assert v.read_toml(good, "scenario") == ("a = 1\n", {"a": 1})
