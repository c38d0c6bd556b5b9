"""The terrain of the MuJoCo model: a collision heightfield and two drawn copies.

Terrain
    A MuJoCo ``hfield`` sampled from ``terrain.heightfield`` over ``region`` at
    ``hfield_resolution`` (default 1 cm), on the lattice through the origin (samples at
    ``k * resolution``, where the edges of forbidden cells and stepping stones lie when a
    cell is a whole number of samples wide). A heightfield puts a 1-resolution-wide ramp at
    every height discontinuity; each sample takes the highest of the four cells that meet
    at it, so every ramp lies on the low side of its edge: ground that ``terrain`` calls
    solid is flat in MuJoCo up to its very edge, and a hole is exact at its rim. (With ramps
    centred on the edges, a foot standing a few millimetres inside a solid cell stood on the
    ramp's shoulder and slid into the hole under load; docs/mujoco.md, "Sharp rims".)
    Holes are pits ``terrain.hole_depth`` (0.3 m) deep; with 1 cm sampling a 4 cm forbidden
    cell is a pit 4 cm wide at the rim and 2 cm at the floor (each wall leans 1 cm over the
    0.3 m: 2 mm over the 5 cm a foot reaches down), into which a 1 cm foot sphere drops.
    Solid cells are *not* boxes: a box per solid cell would be ~ 10^4 geoms over a 6 m
    square, while the heightfield gives a near-vertical wall (0.3 m over 1 cm) at a
    fraction of the collision cost. Step risers become 1 cm ramps.

Drawn terrain
    The colliding heightfield is in geom group 3, which MuJoCo's default visual options
    hide; two non-colliding copies are drawn instead (:class:`VisualTerrain`): a 1.6 m
    patch at the collision resolution that the video recorder keeps under the robot, and a
    5 cm far field with the patch carved out. Drawing the 1 cm field of a 7 m x 7 m region
    costs ~0.5 s a frame with Mesa's software OpenGL; the two copies ~0.09 s at 640 x 360.

"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from freegait import validation
from freegait.errors import ConfigError
from freegait.interface import Terrain as TerrainProtocol
from freegait.sim.mujoco_parts import builtin_texture, set_contact
from freegait.terrain.base import Heightfield, sample_axes

#: Name of the terrain heightfield geom (collides; in COLLISION_GROUP, not drawn).
TERRAIN_GEOM = "terrain"
#: Geom group of the collision terrain: hidden by MuJoCo's default visual options.
COLLISION_GROUP = 3
#: Names of the drawn, non-colliding copies of the terrain (see VisualTerrain).
VISUAL_NEAR = "terrain_near"
VISUAL_FAR = "terrain_far"
#: Side [m] of the fine patch drawn around the robot, and the far field's spacing [m].
VISUAL_NEAR_SIZE = 1.6
VISUAL_FAR_RESOLUTION = 0.05
#: Coarsest spacing [m] of the drawn patch near the robot (finer collision grids are drawn
#: at this spacing: a quarter of the triangles of a 1 cm grid, and the look of 5 cm cells
#: and 2 cm bumps is kept; docs/performance.md).
VISUAL_NEAR_RESOLUTION = 0.02
#: Side [m] of a checker square of the drawn ground.
CHECKER = 0.1
#: The far field is drawn this much [m] lower where the patch covers it.
VISUAL_FAR_DROP = 0.02

# Collision bits: terrain geoms (type 1) touch only robot geoms (affinity 2).
TERRAIN_CONTYPE, TERRAIN_CONAFFINITY = 1, 2


def check_region(region: Sequence[float], resolution: float) -> tuple[float, float, float, float]:
    if len(region) != 4:
        raise ConfigError(
            "sim.region", f"must be (x_min, x_max, y_min, y_max) in m, got {region!r}"
        )
    x0, x1, y0, y1 = (validation.real(v, f"sim.region[{i}]") for i, v in enumerate(region))
    if x1 <= x0 or y1 <= y0:
        raise ConfigError("sim.region", f"need x_min < x_max and y_min < y_max, got {region!r}")
    validation.real(resolution, "sim.hfield_resolution", lo=0.0, lo_open=True, unit="m")
    if min(x1 - x0, y1 - y0) < 2 * resolution:
        raise ConfigError("sim.region", "must span at least two heightfield samples per axis")
    n = ((x1 - x0) / resolution + 1) * ((y1 - y0) / resolution + 1)
    if n > 2.5e7:
        raise ConfigError(
            "sim.hfield_resolution",
            f"{resolution:g} m over the region gives {n:.3g} samples (limit 2.5e7); "
            "coarsen the resolution or shrink the region",
        )
    return x0, x1, y0, y1



def add_terrain(
    spec: mujoco.MjSpec,
    terrain: object,
    region: tuple[float, float, float, float],
    resolution: float,
    friction: float,
    solref: tuple[float, float],
    solimp: tuple[float, float, float],
) -> None:
    """Add the collision heightfield of ``terrain`` over ``region``, its ground material and
    its drawn copies to ``spec`` (module docstring)."""
    grid = _sample_box(region, resolution)
    hf = _solid_biased(terrain, grid, resolution)  # type: ignore[arg-type]
    data, lo, span = _normalised(hf.heights)
    rx, ry = _add_hfield_asset(spec, hf, data, span)
    _add_ground_material(spec, rx, ry)
    geom = spec.worldbody.add_geom()
    geom.name = TERRAIN_GEOM
    geom.type = mujoco.mjtGeom.mjGEOM_HFIELD
    geom.hfieldname = TERRAIN_GEOM
    geom.pos = [hf.x_min + rx, hf.y_min + ry, lo]
    geom.material = "ground_mat"
    geom.contype, geom.conaffinity = TERRAIN_CONTYPE, TERRAIN_CONAFFINITY
    set_contact(geom, friction, solref, solimp)
    geom.group = COLLISION_GROUP  # not drawn: the visual copies below are
    _add_visual_terrain(spec, terrain, grid, resolution, lo, span)


def _sample_box(
    region: tuple[float, float, float, float], resolution: float
) -> tuple[float, float, float, float]:
    """The first and last sample coordinates covering ``region``, on the lattice
    ``k * resolution`` (module docstring)."""
    x0, x1, y0, y1 = region
    return (math.floor(x0 / resolution) * resolution, math.ceil(x1 / resolution) * resolution,
            math.floor(y0 / resolution) * resolution, math.ceil(y1 / resolution) * resolution)


#: Offset [m] of the four points around a sample whose solidity it takes: far below any
#: resolution, far above the rounding of ``k * resolution``.
EDGE_PROBE_M = 1e-7


def _solid_biased(
    terrain: TerrainProtocol, grid: tuple[float, float, float, float], resolution: float
) -> Heightfield:
    """``terrain``'s heightfield on ``grid``, where a sample is solid when the terrain is
    solid just beside it in any of the four diagonal directions (module docstring): the
    surface at the sample, less ``hole_depth`` only where all four cells are holes. A jump
    of the surface itself (a step's riser) keeps the ramp where the samples put it."""
    sx0, sx1, sy0, sy1 = grid
    xs, ys = sample_axes(sx0, sx1, sy0, sy1, resolution)
    x, y = xs[None, :], ys[:, None]
    e = EDGE_PROBE_M
    solid = np.zeros((len(ys), len(xs)), dtype=bool)
    for dx, dy in ((e, e), (-e, e), (e, -e), (-e, -e)):
        solid |= terrain.solid(x + dx, y + dy)
    surface = terrain.surface(x, y)
    return Heightfield(sx0, sy0, resolution, np.where(solid, surface, surface - terrain.hole_depth))


def _normalised(heights: object) -> tuple[np.ndarray, float, float]:
    """Heights scaled to [0, 1] as MuJoCo wants them, the lowest height and the span [m]."""
    h = np.asarray(heights, dtype=float)
    if not np.all(np.isfinite(h)):
        raise ConfigError("terrain", "heightfield has non-finite heights")
    lo, hi = float(h.min()), float(h.max())
    span = hi - lo
    if span < 1e-9:
        # MuJoCo normalises the data to [0, 1]; a flat field becomes zeros at elevation lo.
        return np.zeros_like(h), lo, 1e-6
    return (h - lo) / span, lo, span


def _add_hfield_asset(
    spec: mujoco.MjSpec, hf: Any, data: np.ndarray, span: float
) -> tuple[float, float]:
    """The heightfield asset; returns its half sizes [m] in x and y."""
    asset = spec.add_hfield()
    asset.name = TERRAIN_GEOM
    asset.nrow, asset.ncol = hf.ny, hf.nx
    rx = 0.5 * (hf.x_max - hf.x_min)
    ry = 0.5 * (hf.y_max - hf.y_min)
    # size = (radius x, radius y, elevation z, base depth below the lowest sample).
    asset.size = [rx, ry, span, 0.1]
    asset.userdata = data.ravel().astype(np.float32).tolist()
    return rx, ry


def _add_ground_material(spec: mujoco.MjSpec, rx: float, ry: float) -> None:
    """A checker of 10 cm squares over a field of half sizes ``rx``, ``ry`` [m]."""
    builtin_texture(spec, "ground_tex", mujoco.mjtTexture.mjTEXTURE_2D,
                    mujoco.mjtBuiltin.mjBUILTIN_CHECKER, (0.62, 0.60, 0.55), (0.45, 0.44, 0.40))
    mat = spec.add_material()
    mat.name = "ground_mat"
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "ground_tex"
    mat.texrepeat = [2.0 * rx / 0.2, 2.0 * ry / 0.2]  # 10 cm checker squares
    mat.reflectance = 0.05


def _visual_scale(lo: float, span: float) -> tuple[float, float]:
    """Base z and elevation range of the visual heightfields (see VisualTerrain)."""
    return lo - VISUAL_FAR_DROP, span + VISUAL_FAR_DROP


@dataclass(frozen=True)
class VisualTerrain:
    """Where the drawn terrain is: a fine patch near the robot over a coarse far field.

    Rendering a 1 cm heightfield over a whole region costs ~2 us per sample per frame with
    a software OpenGL (0.5 s a frame for 7 m x 7 m), so the renderer draws two copies that
    never collide instead: ``terrain_near``, a ``near_size`` square at the collision
    resolution that :class:`freegait.video.VideoRecorder` moves with the robot, and
    ``terrain_far``, the region at ``far_resolution`` with the patch carved out (dropped
    below the patch), so the two never overlap.
    """

    lo: float
    span: float
    resolution: float
    near_size: float
    far_resolution: float
    far_origin: tuple[float, float]
    far_shape: tuple[int, int]

    def near_samples(self) -> int:
        return round(self.near_size / self.resolution) + 1

    def near_corner(self, x: float, y: float) -> tuple[float, float]:
        """Lower-left sample of the patch centred near (x, y): a whole number of checker
        periods from the far field's corner, so both draw the same checker squares."""
        half, period = 0.5 * self.near_size, 2 * CHECKER
        fx0, fy0 = self.far_origin
        return (fx0 + round((x - half - fx0) / period) * period,
                fy0 + round((y - half - fy0) / period) * period)

    def near_data(self, terrain: object, x0: float, y0: float) -> np.ndarray:
        n = self.near_samples()
        hf = terrain.heightfield(  # type: ignore[attr-defined]
            x0, x0 + (n - 1) * self.resolution, y0, y0 + (n - 1) * self.resolution,
            self.resolution,
        )
        h = np.asarray(hf.heights, dtype=float)[:n, :n]
        base, scale = _visual_scale(self.lo, self.span)
        return np.clip((h - base) / scale, 0.0, 1.0)

    def far_data(self, far_heights: np.ndarray, x0: float, y0: float) -> np.ndarray:
        """Far-field data with the patch at lower-left (x0, y0) carved out."""
        base, scale = _visual_scale(self.lo, self.span)
        data = np.clip((far_heights - base) / scale, 0.0, 1.0)
        fx0, fy0 = self.far_origin
        r = self.far_resolution
        size = (self.near_samples() - 1) * self.resolution
        i0 = math.ceil((x0 - fx0) / r) + 1
        i1 = math.floor((x0 + size - fx0) / r) - 1
        j0 = math.ceil((y0 - fy0) / r) + 1
        j1 = math.floor((y0 + size - fy0) / r) - 1
        ny, nx = data.shape
        if i1 >= i0 and j1 >= j0:
            data[max(j0, 0):min(j1 + 1, ny), max(i0, 0):min(i1 + 1, nx)] = 0.0
        return data


def _add_hfield_geom(spec: mujoco.MjSpec, name: str, x0: float, y0: float, res: float,
                     data: np.ndarray, base: float, scale: float) -> None:
    ny, nx = data.shape
    asset = spec.add_hfield()
    asset.name = name
    asset.nrow, asset.ncol = ny, nx
    rx, ry = 0.5 * (nx - 1) * res, 0.5 * (ny - 1) * res
    asset.size = [rx, ry, scale, 0.05]
    asset.userdata = data.ravel().astype(np.float32).tolist()
    geom = spec.worldbody.add_geom()
    geom.name = name
    geom.type = mujoco.mjtGeom.mjGEOM_HFIELD
    geom.hfieldname = name
    geom.pos = [x0 + rx, y0 + ry, base]
    mat = spec.add_material()
    mat.name = f"{name}_mat"
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "ground_tex"
    mat.texrepeat = [2.0 * rx / (2 * CHECKER), 2.0 * ry / (2 * CHECKER)]
    mat.reflectance = 0.05
    geom.material = mat.name
    geom.contype = geom.conaffinity = 0
    geom.group = 0


def _add_visual_terrain(spec: mujoco.MjSpec, terrain: object,
                        bounds: tuple[float, float, float, float], resolution: float,
                        lo: float, span: float) -> None:
    sx0, sx1, sy0, sy1 = bounds
    far_res = max(VISUAL_FAR_RESOLUTION, resolution)
    fx0 = (math.floor(sx0 / far_res - 0.5) + 0.5) * far_res
    fy0 = (math.floor(sy0 / far_res - 0.5) + 0.5) * far_res
    fx1 = (math.ceil(sx1 / far_res - 0.5) + 0.5) * far_res
    fy1 = (math.ceil(sy1 / far_res - 0.5) + 0.5) * far_res
    far = np.asarray(terrain.heightfield(fx0, fx1, fy0, fy1, far_res).heights,  # type: ignore[attr-defined]
                     dtype=float)
    near_res = max(VISUAL_NEAR_RESOLUTION, resolution)
    near_size = min(VISUAL_NEAR_SIZE, sx1 - sx0, sy1 - sy0)
    near_size = max(2, round(near_size / near_res)) * near_res
    view = VisualTerrain(lo=lo, span=span, resolution=near_res, near_size=near_size,
                         far_resolution=far_res, far_origin=(fx0, fy0),
                         far_shape=far.shape)
    x0, y0 = view.near_corner(0.0, 0.0)
    base, scale = _visual_scale(lo, span)
    _add_hfield_geom(spec, VISUAL_NEAR, x0, y0, near_res, view.near_data(terrain, x0, y0),
                     base, scale)
    _add_hfield_geom(spec, VISUAL_FAR, fx0, fy0, far_res, view.far_data(far, x0, y0),
                     base, scale)


def visual_terrain(model: mujoco.MjModel, terrain: object) -> tuple[VisualTerrain, np.ndarray]:
    """The :class:`VisualTerrain` of a compiled model, and its far-field heights [m]."""
    def grid(name: str) -> tuple[float, float, float, int, int]:
        g = model.geom(name)
        h = model.hfield(name)
        nrow, ncol = int(h.nrow[0]), int(h.ncol[0])
        rx, ry = float(h.size[0]), float(h.size[1])
        return (float(g.pos[0]) - rx, float(g.pos[1]) - ry, 2 * rx / (ncol - 1), nrow, ncol)

    coll = model.hfield(TERRAIN_GEOM)
    lo = float(model.geom(TERRAIN_GEOM).pos[2])
    span = float(coll.size[2])
    _, _, res, _, near_n = grid(VISUAL_NEAR)
    fx0, fy0, far_res, fny, fnx = grid(VISUAL_FAR)
    far = np.asarray(terrain.heightfield(  # type: ignore[attr-defined]
        fx0, fx0 + (fnx - 1) * far_res, fy0, fy0 + (fny - 1) * far_res, far_res).heights,
        dtype=float)[:fny, :fnx]
    view = VisualTerrain(lo=lo, span=span, resolution=res, near_size=(near_n - 1) * res,
                         far_resolution=far_res, far_origin=(fx0, fy0), far_shape=(fny, fnx))
    return view, far


def place_visual_patch(model: mujoco.MjModel, terrain: object, view: VisualTerrain,
                       far: np.ndarray, x: float, y: float) -> tuple[float, float]:
    """Centre the drawn fine patch near (x, y): rewrites both visual heightfields' data and
    the patch's position in ``model`` (re-upload them to a render context afterwards).
    Returns the patch's lower-left sample. Physics is untouched: neither copy collides."""
    x0, y0 = view.near_corner(x, y)
    near = model.hfield(VISUAL_NEAR)
    n = view.near_samples()
    adr = int(model.hfield_adr[near.id])
    model.hfield_data[adr:adr + n * n] = view.near_data(terrain, x0, y0).ravel()
    half = 0.5 * (n - 1) * view.resolution
    gid = model.geom(VISUAL_NEAR).id
    model.geom_pos[gid, :2] = [x0 + half, y0 + half]
    fid = model.hfield(VISUAL_FAR).id
    fadr = int(model.hfield_adr[fid])
    model.hfield_data[fadr:fadr + far.size] = view.far_data(far, x0, y0).ravel()
    return x0, y0
