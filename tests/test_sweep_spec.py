"""Sweep files: parsing, the grid, and one clear line (exit 2) for every bad file."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

from freegait import cli
from freegait.sweep import load_sweep
from freegait.sweep.grid import apply_values, build_scenarios, expand
from freegait.sweep.spec import SweepError
from sweep_texts import base

BASE = base(0.5, terrain="forbidden_cells")


def sweep_text(axes: str, extra: str = "") -> str:
    return f"{extra}\n{BASE}\n[axes]\n{axes}\n"


# ---- parsing and the grid ------------------------------------------------------------------
def test_axes_forms_and_grid_order() -> None:
    spec = load_sweep(sweep_text(
        '"terrain.density" = [0, 0.25]\n'
        '"terrain.seed" = { range = [0, 3] }\n'
        '"commands" = [[{t=0, radius=inf}], [{t=0, radius=0.5}]]\n',
        'name = "s"',
    ).replace("[axes]", "[labels]\ncommands = [\"straight\", \"turn\"]\n[axes]"))
    assert [a.name for a in spec.axes] == ["terrain.density", "terrain.seed", "commands"]
    assert spec.axes[1].values == (0, 1, 2)
    assert spec.axes[2].labels == ("straight", "turn")
    assert spec.replicates == ("terrain.seed",)
    assert [a.name for a in spec.cell_axes] == ["terrain.density", "commands"]
    episodes = expand(spec)
    assert len(episodes) == spec.n_episodes == 12
    # The last axis varies fastest.
    assert [e.choice for e in episodes[:3]] == [(0, 0, 0), (0, 0, 1), (0, 1, 0)]
    assert episodes[1].labels(spec.axes) == {
        "terrain.density": "0", "terrain.seed": "0", "commands": "turn"}
    assert len({e.id for e in episodes}) == 12
    scenarios = build_scenarios(spec, episodes)
    assert scenarios[1].schedule.commands[0].radius == 0.5
    assert scenarios[2].terrain_params["seed"] == 1
    assert scenarios[11].terrain_params["density"] == 0.25


def test_range_forms_and_bare_dotted_keys() -> None:
    for raw, values in [('"range(4)"', [0, 1, 2, 3]), ('"range(2, 8, 2)"', [2, 4, 6]),
                        ("{ range = 3 }", [0, 1, 2]), ("{ range = [5, 7] }", [5, 6]),
                        ("{ values = [1, 9] }", [1, 9])]:
        spec = load_sweep(sweep_text(f"terrain.seed = {raw}"))  # bare dotted key: nested
        assert spec.axes[0].name == "terrain.seed"
        assert list(spec.axes[0].values) == values


def test_ids_are_stable_and_depend_on_base_and_values() -> None:
    text = sweep_text('"terrain.seed" = [0, 1]')
    a, b = expand(load_sweep(text)), expand(load_sweep("# comment\n" + text))
    assert [e.id for e in a] == [e.id for e in b]
    c = expand(load_sweep(text.replace("duration = 0.5", "duration = 0.6")))
    assert not {e.id for e in a} & {e.id for e in c}
    d = expand(load_sweep(sweep_text('"terrain.seed" = [1, 2]')))
    assert a[1].id == d[0].id  # same base and values: same episode


def test_indexed_paths_and_new_tables() -> None:
    spec = load_sweep(sweep_text('"commands[0].radius" = [inf, -0.0, 0.0]\n'
                                 '"controller.duty_delay" = [0.0, 0.1]'))
    data = apply_values(spec.base, spec.axes, [-0.0, 0.1])
    assert math.copysign(1.0, data["commands"][0]["radius"]) == -1.0
    assert data["controller"] == {"duty_delay": 0.1}
    assert "controller" not in spec.base  # the base is not modified
    assert len({e.id for e in expand(spec)}) == 6  # -0.0 and 0.0 are different values


def test_base_file_relative_to_the_sweep_file(tmp_path: Path) -> None:
    (tmp_path / "scen").mkdir()
    (tmp_path / "scen/base.toml").write_text("duration = 0.5\n[[commands]]\nt = 0\nradius = inf\n")
    path = tmp_path / "s.toml"
    path.write_text('base = "scen/base.toml"\n[axes]\n"controller.balance" = ["trajectory", '
                    '"free"]\n')
    spec = load_sweep(path)
    assert spec.name == "s"
    assert spec.base["duration"] == 0.5
    scenarios = build_scenarios(spec, expand(spec))
    assert [s.controller.balance for s in scenarios] == ["trajectory", "free"]


# ---- bad files: exit 2, one line, the field named -------------------------------------------
BAD = [
    (sweep_text('"terrain.seed" = [0]', "colour = 1"), "colour: unknown field"),
    (sweep_text('"terrain.densty" = [0.1]'), "axes.terrain.densty: 0.1: unknown field"),
    (sweep_text('"controller.speeed" = [0.1]'), "axes.controller.speeed: 0.1: unknown field"),
    (sweep_text('"colour" = [1]'), "axes.colour: 1: unknown field"),
    (sweep_text('"terrain.density" = []'), "axes.terrain.density: empty axis"),
    (sweep_text('"terrain.seed" = "range(0)"'), "axes.terrain.seed: empty axis"),
    (sweep_text('"terrain.density" = 0.3'), "axes.terrain.density: must be a list of values"),
    (sweep_text('"terrain.density" = "0..5"'), "axes.terrain.density: must be a list"),
    (sweep_text('"terrain.density" = ["dense"]'), "axes.terrain.density: 'dense': must be"),
    (sweep_text('"terrain.density" = [0.1, -0.2]'), "axes.terrain.density: -0.2: must be"),
    (sweep_text('"terrain.seed" = { range = [0, 2.5] }'), "axes.terrain.seed.range: a range"),
    (sweep_text('"terrain.seed" = { range = 3, step = 1 }'),
     "axes.terrain.seed.step: unknown field"),
    (sweep_text('"terrain.seed" = [1, 2, 1]'), "axes.terrain.seed[2]: repeats value [0]"),
    (sweep_text('"controller.duty_delay" = [0.0, nan]'), "axes.controller.duty_delay[1]: NaN"),
    (sweep_text('"controller.balance" = [true]'), "axes.controller.balance: true: must be one"),
    (sweep_text('"commands" = [[{t=0, radius=inf}], [{t=1, radius=inf}]]'),
     "axes.commands: value 1: commands[0].t: the first command must start at t = 0"),
    (sweep_text('"commands" = [5]'), "axes.commands: 5: must be one or more"),
    (sweep_text('"terrain.seed" = [0]\n"terrain" = [{kind="flat"}]'),
     "axes.terrain: overlaps axis terrain.seed"),
    (sweep_text('"commands[4].radius" = [1.0]'), "axes.commands[4].radius: commands[4] does not"),
    (sweep_text('"terrain..seed" = [1]'),
     "axes.terrain..seed: 'terrain..seed' is not a scenario field"),
    (sweep_text('"terrain.seed" = [0]').replace("duration = 0.5", "duration = -1"),
     "base.duration: must be > 0"),
    ("[axes]\n\"terrain.seed\" = [0]\n", "base: missing"),
    ('base = 3\n[axes]\n"terrain.seed" = [0]\n', "base: must be a scenario file name"),
    ('base = "nowhere.toml"\n[axes]\n"terrain.seed" = [0]\n', "base: no such file"),
    (BASE, "axes: missing"),
    (BASE + "[axes]\n", "axes: empty"),
    (sweep_text('"terrain.seed" = [0]', "[success]\ndistance_m = \"far\""),
     "success.distance_m: must be a number"),
    (sweep_text('"terrain.seed" = [0]', "[success]\nfalls = 0"), "success.falls: unknown field"),
    (sweep_text('"terrain.seed" = [0]', "[success]\nno_fall = 1"), "success.no_fall: must be"),
    (sweep_text('"commands" = [[{t=0, radius=inf}]]', '[labels]\ncommands = ["a", "b"]'),
     "labels.commands: gives 2 labels for 1 values"),
    (sweep_text('"terrain.seed" = [0]', '[labels]\ncommands = ["a"]'),
     "labels.commands: no such axis"),
    (sweep_text('"terrain.seed" = [0, 1]', '[labels]\n"terrain.seed" = ["a", "b"]'),
     "labels.terrain.seed: only axes of tables or lists"),
    (sweep_text('"terrain.seed" = [0]', '[summary]\nreplicates = ["seed"]'),
     "summary.replicates: no axis 'seed'"),
    (sweep_text('"terrain.seed" = [0]', "name = 3"), "name: must be a non-empty string"),
    ("this is = = not toml", "sweep: invalid TOML"),
]


@pytest.mark.parametrize(("text", "expected"), BAD, ids=[e for _, e in BAD])
def test_bad_sweep_files_exit_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, expected: str
) -> None:
    path = tmp_path / "bad.toml"
    path.write_text(text)
    out = tmp_path / "out"
    code = cli.main(["sweep", str(path), "--out", str(out), "--workers", "1", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"freegait: error: {expected}"), lines[0]
    assert not out.exists()  # nothing written


def test_first_bad_grid_point_is_reported() -> None:
    spec = load_sweep(sweep_text('"terrain.density" = [0.1, 0.2, 1.5, 2.0]\n'
                                 '"terrain.seed" = [0, 1]'))
    with pytest.raises(SweepError) as info:
        build_scenarios(spec, expand(spec), chunk=3)
    assert info.value.field == "axes.terrain.density"
    assert info.value.message.startswith("1.5: ")
    assert "terrain.density = 1.5, terrain.seed = 0" in info.value.message


@pytest.mark.parametrize(("options", "expected"), [
    (["--workers", "0"], "--workers: must be an integer >= 1"),
    (["--address", "ray://x:1"], "--address: only with --engine ray"),
])
def test_bad_options(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], options: list[str], expected: str
) -> None:
    path = tmp_path / "s.toml"
    path.write_text(sweep_text('"terrain.seed" = [0]'))
    code = cli.main(["sweep", str(path), "--out", str(tmp_path / "o"), "--quiet", *options])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err == [f"freegait: error: {expected}"] or err[0].startswith(
        f"freegait: error: {expected}")
    assert not (tmp_path / "o").exists()


def test_missing_ray_is_a_clear_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    path = tmp_path / "s.toml"
    path.write_text(sweep_text('"terrain.seed" = [0]'))
    code = cli.main(["sweep", str(path), "--out", str(tmp_path / "o"), "--engine", "ray"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1
    assert err[0].startswith("freegait: error: --engine: ray is not installed")
    assert "freegait[ray]" in err[0]


def test_example_sweep_is_valid() -> None:
    root = Path(__file__).resolve().parents[1]
    spec = load_sweep(root / "examples/sweep_density.toml")
    assert spec.n_episodes == 360
    assert spec.replicates == ("terrain.seed",)
    assert [a.name for a in spec.cell_axes] == ["terrain.density", "commands"]
    scenarios = build_scenarios(spec, expand(spec))
    assert {s.terrain_params["density"] for s in scenarios} == {0.0, 0.1, 0.2, 0.3, 0.4, 0.5}


def test_the_timed_study_is_480_mujoco_episodes_of_15_s() -> None:
    # docs/performance.md times this study; its size is what the figure means.
    root = Path(__file__).resolve().parents[1]
    spec = load_sweep(root / "benchmarks/study480.toml")
    assert spec.n_episodes == 480
    scenarios = build_scenarios(spec, expand(spec))
    assert {s.sim for s in scenarios} == {"mujoco"}
    assert {s.duration for s in scenarios} == {15.0}
    assert {s.terrain_params["density"] for s in scenarios} == {0.1, 0.2, 0.3, 0.4}
