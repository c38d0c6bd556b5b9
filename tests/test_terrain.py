"""Tests for freegait.terrain: shapes, determinism, closed forms, holes, registry errors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from freegait.errors import ConfigError
from freegait.terrain import (
    NORMAL_STEP,
    TERRAIN_KINDS,
    Heightfield,
    Terrain,
    flat,
    forbidden_cells,
    make_terrain,
    rough,
    slope,
    stepping_stones,
    steps,
    terrain_parameters,
)

# One representative of each kind, random ones with parameters where the seed matters.
EXAMPLES = {
    "flat": lambda seed: flat(height=0.1),
    "rough": lambda seed: rough(seed=seed),
    "forbidden_cells": lambda seed: forbidden_cells(seed=seed),
    "stepping_stones": lambda seed: stepping_stones(seed=seed, jitter=0.015, missing=0.2),
    "steps": lambda seed: steps(),
    "slope": lambda seed: slope(),
}
RANDOM_KINDS = ("rough", "forbidden_cells", "stepping_stones")


@pytest.fixture(scope="module")
def terrains() -> dict[str, Terrain]:
    return {k: f(0) for k, f in EXAMPLES.items()}


def test_examples_cover_all_kinds() -> None:
    assert set(EXAMPLES) == set(TERRAIN_KINDS)


# -- common behaviour ------------------------------------------------------------------


@pytest.mark.parametrize("kind", TERRAIN_KINDS)
def test_broadcast_shapes(terrains: dict[str, Terrain], kind: str) -> None:
    t = terrains[kind]
    assert t.kind == kind
    x = np.linspace(-1.0, 1.0, 5)[None, :]
    y = np.linspace(-2.0, 2.0, 3)[:, None]
    for f in (t.height, t.solid, t.ground_height, t.surface, t.hole_floor):
        assert f(x, y).shape == (3, 5)
        assert f(0.3, 0.2).shape == ()
        assert f([0.1, 0.2], 0.0).shape == (2,)
    assert t.solid(x, y).dtype == bool
    n = t.normal(x, y)
    assert n.shape == (3, 5, 3)
    np.testing.assert_allclose(np.linalg.norm(n, axis=-1), 1.0, atol=1e-12)
    assert np.all(n[..., 2] > 0)


@pytest.mark.parametrize("kind", TERRAIN_KINDS)
def test_height_solid_ground_consistent(terrains: dict[str, Terrain], kind: str) -> None:
    t = terrains[kind]
    rng = np.random.default_rng(1)
    x, y = rng.uniform(-30, 30, (2, 2000))  # also far outside any tile
    s, sol, h, g = t.surface(x, y), t.solid(x, y), t.height(x, y), t.ground_height(x, y)
    assert np.all(np.isfinite(h))
    np.testing.assert_array_equal(h[sol], s[sol])
    np.testing.assert_allclose(h[~sol], s[~sol] - t.hole_depth)
    np.testing.assert_array_equal(g[sol], h[sol])
    assert np.all(g[~sol] == -np.inf)


@pytest.mark.parametrize("kind", TERRAIN_KINDS)
def test_start_area_solid(terrains: dict[str, Terrain], kind: str) -> None:
    t = terrains[kind]
    r = np.sqrt(np.random.default_rng(2).uniform(0, 0.35**2, 500))
    a = np.random.default_rng(3).uniform(0, 2 * np.pi, 500)
    assert np.all(t.solid(r * np.cos(a), r * np.sin(a)))


@pytest.mark.parametrize("kind", RANDOM_KINDS)
def test_determinism(kind: str) -> None:
    a, b, c = EXAMPLES[kind](5), EXAMPLES[kind](5), EXAMPLES[kind](6)
    x, y = np.random.default_rng(0).uniform(-5, 5, (2, 5000))
    np.testing.assert_array_equal(a.height(x, y), b.height(x, y))
    np.testing.assert_array_equal(a.solid(x, y), b.solid(x, y))
    assert a == b
    assert not np.array_equal(a.height(x, y), c.height(x, y))


@pytest.mark.parametrize("kind", TERRAIN_KINDS)
def test_describe_json_roundtrip(terrains: dict[str, Terrain], kind: str) -> None:
    t = terrains[kind]
    d = json.loads(json.dumps(t.describe()))
    assert d["kind"] == kind
    t2 = make_terrain(**d)
    assert t2 == t
    x, y = np.random.default_rng(0).uniform(-3, 3, (2, 200))
    np.testing.assert_array_equal(t2.height(x, y), t.height(x, y))


# -- rough -----------------------------------------------------------------------------


def test_rough_amplitude_exact_on_grid() -> None:
    t = rough(amplitude=0.05, wavelength=0.4, seed=3)
    assert np.max(np.abs(t.grid)) == pytest.approx(0.05, abs=1e-12)
    assert t.spacing <= 0.4 / 10 + 1e-12
    # Evaluating height() at the grid nodes reproduces the grid (interpolation is exact there).
    n = t.grid.shape[0]
    idx = np.arange(n)
    h = t.height(idx[None, :] * t.spacing, idx[:, None] * t.spacing)
    np.testing.assert_allclose(h, t.grid, atol=1e-12)
    assert abs(np.max(np.abs(h)) - 0.05) < 1e-9


def test_rough_periodic() -> None:
    t = rough(seed=4, period=20.0)
    x, y = np.random.default_rng(0).uniform(-10, 10, (2, 1000))
    h = t.height(x, y)
    np.testing.assert_allclose(t.height(x + 20.0, y), h, atol=1e-9)
    np.testing.assert_allclose(t.height(x, y - 40.0), h, atol=1e-9)
    np.testing.assert_allclose(t.height(x + 60.0, y + 20.0), h, atol=1e-9)


def test_rough_smooth() -> None:
    a, lam = 0.03, 0.3
    t = rough(amplitude=a, wavelength=lam, seed=1)
    xs = np.linspace(-2.0, 2.0, 2001)
    d = xs[1] - xs[0]
    h = t.height(xs[None, :], xs[:, None])
    slopes = np.concatenate([np.diff(h, axis=0).ravel(), np.diff(h, axis=1).ravel()]) / d
    # A band-limited field has slopes of order 2*pi*a/lam; white noise at the grid spacing
    # would reach ~2*a/(lam/10) = 20 a/lam.
    assert np.max(np.abs(slopes)) < 10.0 * a / lam
    # Not degenerate: there is real relief.
    assert np.max(np.abs(slopes)) > 1.0 * a / lam
    # C1: the second difference quotient stays of order a (2 pi / lam)^2; a kink at grid
    # lines (bilinear interpolation) would make it grow like slope_jump / d = O(1/d).
    curvature = np.max(np.abs(np.diff(h, 2, axis=1))) / d**2
    assert curvature < 3.0 * a * (2 * np.pi / lam) ** 2


def test_rough_dominant_wavelength() -> None:
    lam = 0.5
    t = rough(amplitude=0.03, wavelength=lam, seed=2, start_clear_radius=0.0)
    spec = np.abs(np.fft.fft2(t.grid)) ** 2
    k = np.fft.fftfreq(t.grid.shape[0], d=t.spacing)
    kr = np.hypot(k[None, :], k[:, None])
    mean_k = np.sum(kr * spec) / np.sum(spec)
    assert 0.7 / lam < mean_k < 1.4 / lam


def test_rough_start_disc_level() -> None:
    t = rough(amplitude=0.05, seed=7)
    r = np.sqrt(np.random.default_rng(0).uniform(0, 0.35**2, 3000))
    a = np.random.default_rng(1).uniform(0, 2 * np.pi, 3000)
    x, y = r * np.cos(a), r * np.sin(a)
    assert np.max(np.abs(t.height(x, y))) < 1e-6
    np.testing.assert_allclose(t.normal(x, y)[..., 2], 1.0, atol=1e-9)
    # ... and the terrain is genuinely rough away from the start.
    far = t.height(np.linspace(1, 3, 100), 0.0)
    assert np.max(np.abs(far)) > 0.01


def test_rough_zero_amplitude_is_flat() -> None:
    t = rough(amplitude=0.0)
    assert np.all(t.height(np.linspace(-5, 5, 50), 1.0) == 0.0)


# -- forbidden cells -------------------------------------------------------------------


def test_forbidden_cells_hole_fraction() -> None:
    density, c = 0.3, 0.04
    t = forbidden_cells(cell=c, density=density, seed=11)
    # Cell centres in a 8 m x 8 m square away from the start disc: 200 x 200 cells.
    centres = (np.arange(200) + 0.5) * c + 1.0
    holes = ~t.solid(centres[None, :], centres[:, None])
    n = holes.size
    frac = holes.mean()
    assert abs(frac - density) < 4.0 * math.sqrt(density * (1 - density) / n)


def test_forbidden_cells_same_cell_same_solidity() -> None:
    c = 0.05
    t = forbidden_cells(cell=c, density=0.5, seed=2)
    rng = np.random.default_rng(0)
    ij = rng.integers(-300, 300, (2, 2000))
    ref = t.solid((ij[0] + 0.5) * c, (ij[1] + 0.5) * c)
    for _ in range(5):
        fx, fy = rng.uniform(1e-6, 1 - 1e-6, (2, 2000))
        np.testing.assert_array_equal(t.solid((ij[0] + fx) * c, (ij[1] + fy) * c), ref)
    assert 0.3 < 1 - ref.mean() < 0.7


def test_forbidden_cells_start_cells_solid() -> None:
    c, r = 0.04, 0.35
    t = forbidden_cells(cell=c, density=0.9, seed=1, start_clear_radius=r)
    # Every cell whose closest point to the origin is inside the disc is entirely solid.
    k = np.arange(-12, 12)
    II, JJ = np.meshgrid(k, k)
    dx = np.maximum.reduce([II * c, np.zeros_like(II * c), -(II + 1) * c])
    dy = np.maximum.reduce([JJ * c, np.zeros_like(JJ * c), -(JJ + 1) * c])
    meets = dx**2 + dy**2 < r**2
    f = np.linspace(0.01, 0.99, 4)
    for fx in f:
        for fy in f:
            s = t.solid((II + fx) * c, (JJ + fy) * c)
            assert np.all(s[meets])
    # Outside the disc, with density 0.9, most cells are holes.
    assert 1 - t.solid((II[~meets] + 0.5) * c, (JJ[~meets] + 0.5) * c).mean() > 0.7


def test_forbidden_cells_hole_floor_and_heightfield() -> None:
    t = forbidden_cells(density=0.4, seed=3, hole_depth=0.25)
    x, y = np.random.default_rng(0).uniform(0.5, 3.0, (2, 3000))
    sol = t.solid(x, y)
    assert 0 < sol.sum() < sol.size
    np.testing.assert_allclose(t.height(x, y)[~sol], -0.25)
    np.testing.assert_allclose(t.height(x, y)[sol], 0.0)
    hf = t.heightfield(0.5, 2.5, -1.0, 1.0, 0.01)
    X, Y = np.meshgrid(hf.xs(), hf.ys())
    pits = ~t.solid(X, Y)
    assert pits.any()
    np.testing.assert_allclose(hf.heights[pits], t.surface(X, Y)[pits] - 0.25)
    assert np.all(hf.heights[pits] <= np.max(hf.heights) - 0.25 + 1e-12)


def test_forbidden_cells_on_rough_base() -> None:
    t = forbidden_cells(seed=2, base="rough")
    base = rough(seed=2)
    x, y = np.random.default_rng(0).uniform(-3, 3, (2, 2000))
    np.testing.assert_allclose(t.surface(x, y), base.height(x, y))
    sol = t.solid(x, y)
    np.testing.assert_allclose(t.height(x, y)[~sol], base.height(x, y)[~sol] - 0.3)
    t2 = forbidden_cells(seed=2, base={"kind": "rough", "amplitude": 0.02, "seed": 9})
    assert t2.base == rough(amplitude=0.02, seed=9)
    # A rough base table without a seed follows the holes' seed.
    t3 = forbidden_cells(seed=5, base={"kind": "rough", "amplitude": 0.02})
    assert t3.base == rough(amplitude=0.02, seed=5)
    assert forbidden_cells(seed=6, base={"kind": "rough"}).base != t3.base


def test_forbidden_cells_zero_density_all_solid() -> None:
    t = forbidden_cells(density=0.0)
    assert np.all(t.solid(*np.random.default_rng(0).uniform(-20, 20, (2, 5000))))


# -- stepping stones -------------------------------------------------------------------


@pytest.mark.parametrize(("jitter", "missing"), [(0.0, 0.0), (0.02, 0.0), (0.015, 0.3)])
def test_stepping_stones_geometry(jitter: float, missing: float) -> None:
    s, g = 0.08, 0.04
    t = stepping_stones(stone=s, gap=g, seed=4, jitter=jitter, missing=missing)
    k = np.arange(-40, 40)
    II, JJ = np.meshgrid(k, k)
    far = np.hypot(II, JJ) * (s + g) > 0.35 + 0.15  # stones well away from the start disc
    cx, cy, present = t.stone_centres(II, JJ)
    assert np.all(t.solid(cx, cy)[present])
    assert not np.any(t.solid(cx, cy)[far & ~present])
    if missing > 0:
        frac_missing = 1 - present[far].mean()
        assert abs(frac_missing - missing) < 4 * math.sqrt(missing * (1 - missing) / far.sum())
    # Just inside a stone edge is solid; just outside it is a hole (far from the start).
    e = 1e-4
    for ox, oy in ((s / 2 - e, 0), (0, s / 2 - e), (-(s / 2 - e), s / 2 - e)):
        assert np.all(t.solid(cx + ox, cy + oy)[present & far])
    for ox, oy in ((s / 2 + e, 0), (0, -(s / 2 + e)), (s / 2 + e, s / 2 + e)):
        assert not np.any(t.solid(cx + ox, cy + oy)[far])


def test_stepping_stones_gaps_are_holes() -> None:
    s, g = 0.08, 0.04
    t = stepping_stones(stone=s, gap=g, seed=1)
    p = s + g
    k = np.arange(5, 60)
    mid = (k + 0.5) * p  # half-way between stone centres: in a gap without jitter
    assert not np.any(t.solid(mid[None, :], (k * p)[:, None]))  # between stones in a row
    assert not np.any(t.solid(mid[None, :], mid[:, None]))
    np.testing.assert_allclose(t.height(mid, 0.0), -t.hole_depth)
    # Area fraction of stone is s^2/p^2.
    x, y = np.random.default_rng(0).uniform(1, 9, (2, 40000))
    frac = t.solid(x, y).mean()
    assert abs(frac - (s / p) ** 2) < 0.01


def test_stepping_stones_periodic() -> None:
    t = stepping_stones(seed=3, jitter=0.02, missing=0.3)
    x, y = np.random.default_rng(0).uniform(-10, 10, (2, 5000))
    np.testing.assert_array_equal(t.solid(x + t.tile, y - 2 * t.tile), t.solid(x, y))


def test_stepping_stones_jitter_limit() -> None:
    with pytest.raises(ConfigError, match=r"terrain\.jitter"):
        stepping_stones(gap=0.04, jitter=0.021)


# -- steps and slope -------------------------------------------------------------------


@settings(max_examples=200, deadline=None)
@given(
    d=st.floats(-5, 30),
    lateral=st.floats(-5, 5),
    direction=st.floats(-math.pi, math.pi),
    height=st.sampled_from([0.03, -0.05, 0.1]),
    count=st.sampled_from([None, 0, 3]),
)
def test_steps_closed_form(
    d: float, lateral: float, direction: float, height: float, count: int | None
) -> None:
    depth, start = 0.3, 0.5
    t = steps(height=height, depth=depth, start_distance=start, direction=direction, count=count)
    k = (d - start) / depth
    # Stay clear of the risers, where rounding of the direction vector decides the side.
    frac = k - math.floor(k)
    if min(frac, 1 - frac) < 1e-6:
        return
    c, s = math.cos(direction), math.sin(direction)
    x, y = d * c - lateral * s, d * s + lateral * c
    n_up = 0 if d < start else math.floor(k) + 1
    if count is not None:
        n_up = min(n_up, count)
    assert float(t.height(x, y)) == pytest.approx(height * n_up, abs=1e-12)
    assert bool(t.solid(x, y))


def test_steps_normals() -> None:
    t = steps(height=0.03, depth=0.3, start_distance=0.5)
    # On a tread the normal is vertical; right at a riser the finite difference sees the jump.
    np.testing.assert_allclose(t.normal([0.65, 0.95], 0.0), [[0, 0, 1], [0, 0, 1]], atol=1e-12)
    n = t.normal(0.8 + NORMAL_STEP / 2, 0.0)
    assert n[0] < -0.99


@pytest.mark.parametrize("angle", [math.radians(10), math.radians(-25), 1.0])
@pytest.mark.parametrize("direction", [0.0, 0.7, -2.5])
def test_slope_closed_form_and_normal(angle: float, direction: float) -> None:
    start = 0.5
    t = slope(angle=angle, direction=direction, start_distance=start)
    c, s = math.cos(direction), math.sin(direction)
    d = np.linspace(-5, 20, 400)
    lateral = np.random.default_rng(0).uniform(-3, 3, d.size)
    x, y = d * c - lateral * s, d * s + lateral * c
    expected = np.where(d > start, math.tan(angle) * (d - start), 0.0)
    np.testing.assert_allclose(t.height(x, y), expected, atol=1e-12)
    on = d > start + 10 * NORMAL_STEP
    want = [-math.sin(angle) * c, -math.sin(angle) * s, math.cos(angle)]
    np.testing.assert_allclose(
        t.normal(x[on], y[on]), np.broadcast_to(want, (on.sum(), 3)), atol=1e-6
    )
    off = d < start - 10 * NORMAL_STEP
    np.testing.assert_allclose(t.normal(x[off], y[off])[:, 2], 1.0, atol=1e-12)


# -- heightfield -----------------------------------------------------------------------


@pytest.mark.parametrize("kind", TERRAIN_KINDS)
def test_heightfield_matches_height(terrains: dict[str, Terrain], kind: str) -> None:
    t = terrains[kind]
    hf = t.heightfield(-1.0, 2.0, -0.5, 0.75, 0.025)
    assert isinstance(hf, Heightfield)
    assert (hf.nx, hf.ny) == (121, 51)
    assert hf.heights.shape == (hf.ny, hf.nx)
    assert hf.x_max == pytest.approx(2.0) and hf.y_max == pytest.approx(0.75)
    j, i = 17, 93
    assert hf.heights[j, i] == t.height(-1.0 + i * 0.025, -0.5 + j * 0.025)
    X, Y = np.meshgrid(hf.xs(), hf.ys())
    np.testing.assert_array_equal(hf.heights, t.height(X, Y))


def test_stepping_stones_heightfield_pits() -> None:
    t = stepping_stones(seed=0)
    hf = t.heightfield(1.0, 3.0, 1.0, 3.0, 0.01)
    X, Y = np.meshgrid(hf.xs(), hf.ys())
    pits = ~t.solid(X, Y)
    assert pits.any() and (~pits).any()
    assert np.all(hf.heights[pits] <= -t.hole_depth + 1e-12)
    assert np.all(hf.heights[~pits] == 0.0)


def test_heightfield_bad_resolution() -> None:
    with pytest.raises(ConfigError, match="resolution"):
        flat().heightfield(0, 1, 0, 1, 0.0)
    with pytest.raises(ConfigError, match="x_max"):
        flat().heightfield(1, 0, 0, 1, 0.1)


# -- registry and validation -----------------------------------------------------------


def test_make_terrain_builds_each_kind() -> None:
    for kind in TERRAIN_KINDS:
        assert make_terrain(kind).kind == kind
    assert make_terrain("steps", height=-0.02, count=2).height(10.0, 0.0) == pytest.approx(-0.04)


def test_unknown_kind() -> None:
    with pytest.raises(ConfigError) as e:
        make_terrain("lava")
    assert e.value.field == "terrain.kind"
    assert "lava" in str(e.value)
    for kind in TERRAIN_KINDS:
        assert kind in str(e.value)


def test_unknown_field() -> None:
    with pytest.raises(ConfigError) as e:
        make_terrain("rough", amplitud=0.1)
    assert e.value.field == "terrain.amplitud"
    assert "amplitude" in str(e.value) and "wavelength" in str(e.value)


@pytest.mark.parametrize(
    ("kind", "params", "field"),
    [
        ("rough", {"amplitude": float("nan")}, "terrain.amplitude"),
        ("rough", {"wavelength": -0.3}, "terrain.wavelength"),
        ("rough", {"seed": -1}, "terrain.seed"),
        ("rough", {"seed": 1.5}, "terrain.seed"),
        ("rough", {"wavelength": 0.001}, "terrain.wavelength"),
        ("forbidden_cells", {"cell": -0.04}, "terrain.cell"),
        ("forbidden_cells", {"cell": 0.0}, "terrain.cell"),
        ("forbidden_cells", {"density": 1.0}, "terrain.density"),
        ("forbidden_cells", {"density": -0.1}, "terrain.density"),
        ("forbidden_cells", {"density": "0.3"}, "terrain.density"),
        ("forbidden_cells", {"base": "lava"}, "terrain.base"),
        ("stepping_stones", {"missing": 1.0}, "terrain.missing"),
        ("stepping_stones", {"stone": float("inf")}, "terrain.stone"),
        ("steps", {"depth": 0.0}, "terrain.depth"),
        ("steps", {"height": float("nan")}, "terrain.height"),
        ("steps", {"count": -1}, "terrain.count"),
        ("slope", {"angle": math.pi / 3}, "terrain.angle"),
        ("slope", {"direction": float("nan")}, "terrain.direction"),
        ("flat", {"hole_depth": 0.0}, "terrain.hole_depth"),
        ("flat", {"height": True}, "terrain.height"),
        ("rough", {"start_clear_radius": -0.1}, "terrain.start_clear_radius"),
    ],
)
def test_invalid_values(kind: str, params: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError) as e:
        make_terrain(kind, **params)
    assert e.value.field == field
    assert str(e.value).startswith(field)
    assert isinstance(e.value, ValueError)


def test_density_message_names_range() -> None:
    with pytest.raises(ConfigError, match=r"terrain\.density: must be a finite number in \[0, 1\)"):
        forbidden_cells(density=1.3)


def test_frozen() -> None:
    t = rough()
    with pytest.raises(AttributeError):
        t.amplitude = 0.1  # type: ignore[misc]
    with pytest.raises(ValueError):
        t.grid[0, 0] = 1.0


@pytest.mark.parametrize("kind", ["rough", "forbidden_cells", "stepping_stones"])
def test_few_point_queries_equal_batch_queries_bit_for_bit(kind: str) -> None:
    # The simulators ask for a robot's feet (a few points, plain-float paths); the same
    # points inside one large query (array paths) must give the very same bits.
    t = make_terrain(kind, seed=4) if kind != "forbidden_cells" else make_terrain(
        kind, seed=4, density=0.4, cell=0.05,
        base={"kind": "rough", "amplitude": 0.02, "wavelength": 0.4, "seed": 4})
    rng = np.random.default_rng(11)
    x = rng.uniform(-25.0, 25.0, 4000)
    y = rng.uniform(-25.0, 25.0, 4000)
    whole = {f: getattr(t, f)(x, y) for f in ("height", "ground_height", "surface", "solid")}
    for start, size in ((0, 1), (1, 2), (3, 3), (6, 6), (12, 8), (20, 16), (36, 17)):
        part = slice(start, start + size)
        for f, want in whole.items():
            got = getattr(t, f)(x[part], y[part])
            assert got.tobytes() == want[part].tobytes(), (f, size)
    # Strided columns of a (k, 3) array, as the simulators pass them.
    feet = np.stack([x[:6], y[:6], np.zeros(6)], axis=1)
    assert t.ground_height(feet[:, 0], feet[:, 1]).tobytes() == whole["ground_height"][:6].tobytes()


def test_rough_surface_matches_catmull_rom_by_hand() -> None:
    # Independent evaluation: separable Catmull-Rom on the node table, one point at a time.
    t = rough(seed=2, amplitude=0.03, wavelength=0.3)
    grid, h, n = t.grid, t.spacing, t.grid.shape[0]

    def weights(f: float) -> list[float]:
        return [0.5 * (-f + 2 * f * f - f**3), 0.5 * (2 - 5 * f * f + 3 * f**3),
                0.5 * (f + 4 * f * f - 3 * f**3), 0.5 * (-f * f + f**3)]

    rng = np.random.default_rng(5)
    for x, y in rng.uniform(-7.0, 7.0, (200, 2)):
        i, j = math.floor(x / h), math.floor(y / h)
        wx, wy = weights(x / h - i), weights(y / h - j)
        want = sum(wy[b] * wx[a] * grid[(j + b - 1) % n, (i + a - 1) % n]
                   for a in range(4) for b in range(4))
        assert float(t.surface(x, y)) == pytest.approx(want, abs=1e-12)


@pytest.mark.filterwarnings("ignore:invalid value encountered in cast:RuntimeWarning")
def test_cells_few_point_path_with_non_finite_points() -> None:
    t = forbidden_cells(seed=1, density=0.5)
    x = np.array([0.0, np.nan, 1.0])
    y = np.array([0.0, 0.0, np.inf])
    big_x, big_y = np.resize(x, 40), np.resize(y, 40)
    assert t.solid(x, y).tolist() == t.solid(big_x, big_y)[:3].tolist()


def test_no_terrain_module_imports_the_registry_back() -> None:
    # The kinds are defined in base/fields/cells; only the package and nothing below it
    # may import the registry (which imports them): no import circle.
    import ast
    from pathlib import Path

    import freegait.terrain as package

    root = Path(package.__file__).parent
    for path in root.glob("*.py"):
        if path.name in ("__init__.py", "registry.py"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else (
                [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            assert not any(n.endswith("registry") for n in names), path.name


@pytest.mark.parametrize("kind", TERRAIN_KINDS)
def test_each_kind_is_defined_once_by_its_dataclass(kind: str) -> None:
    # The parameters are the dataclass's init fields (by their public names) and the
    # defaults are the dataclass's: make_terrain with none equals the bare class.
    import dataclasses

    from freegait.terrain.base import KINDS

    cls = KINDS[kind]
    fields = {f.name for f in dataclasses.fields(cls) if f.init}
    public = {cls._public_names.get(n, n) for n in fields}
    assert set(terrain_parameters(kind)) == public
    assert make_terrain(kind).describe() == cls().describe()
    assert make_terrain(**cls().describe()).describe() == cls().describe()
