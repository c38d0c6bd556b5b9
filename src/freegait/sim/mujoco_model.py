"""Build the MuJoCo model of a :class:`~freegait.robot.RobotModel` on a terrain, via ``MjSpec``.

Everything is generated from the robot model and the terrain object, so there is no second,
hand-written description of the robot that could drift out of step with the kinematics.

Robot
    A free-floating box ``torso`` (``body_mass``, box inertia from its dimensions) with an
    ``imu`` site at the body-frame origin (``framequat``, ``accelerometer``, ``gyro``). Each
    leg is a chain ``<leg>_coxa -> <leg>_femur -> <leg>_tibia`` of hinge joints
    ``<leg>_q1 .. <leg>_q3`` that reproduce :meth:`RobotModel.fk` exactly:

    * ``q1``: coxa yaw about the body z axis at ``mount_in_body``; the coxa frame is the body
      frame turned by ``mount_yaw`` about z, so its x axis is the leg's rest direction;
    * ``q2``: femur elevation at ``(coxa, 0, 0)`` of the coxa frame about the **-y** axis
      (positive lifts the femur);
    * ``q3``: knee at ``(femur, 0, 0)`` of the femur frame about the **+y** axis (positive
      bends the tibia down), the tibia pointing along its frame's x axis;
    * the foot site ``<leg>_foot`` is at ``(tibia, 0, 0)`` of the tibia frame: the FK point.

    Links are capsules along the link with the leg's link masses (MuJoCo computes the
    capsule inertia from the mass, so each link's centre of mass is at its midpoint, as in
    :meth:`RobotModel.com_in_body`). The foot is a massless sphere of ``foot_radius`` centred
    on the FK point, so a foot standing on the ground has its FK point ``foot_radius`` above
    the surface. A touch sensor ``<leg>_touch`` sums the normal force of the foot's
    contacts in its zone (see "Foot sensing").

Foot sensing
    The touch zone is the *sole*: a flat cylinder under the foot sphere, upright in the body
    frame at the reference pose, holding the points of the sphere within ``touch_cone``
    (0.7 rad, 40°) of the body's -z axis. A MuJoCo touch sensor counts a contact whose
    point (or normal ray) lies in its zone, so the sensor feels load from below but not a
    side push: a foot lowered into a pit that rubs the pit's wall, or that rests on the
    rim with a steeply tilted contact normal, feels nothing and keeps descending until the
    controller refuses the foothold, just as the kinematic simulator refuses a foot over a
    hole. With an omnidirectional zone (a sphere around the foot) the controller took the
    wall of a 4 cm pit for ground and stood with feet 3 cm down inside holes. The zone
    turns with the tibia; over a stroke the tibia pitches by about ±10°, so the effective
    cone is 30-50°, still wider than the 3 cm rough ground's steepest slopes (99 % under
    18°).

Servos
    One position actuator per joint, ``ctrlrange`` = joint limits, with stiffness ``kp``
    [N m/rad] and damping ratio ``dampratio`` (MuJoCo turns it into ``kv`` from the joint's
    inertia at the initial pose), torque limited to ``±torque_limit`` [N m]. Joints have
    ``armature`` [kg m^2] (reflected rotor inertia of a geared hobby servo, ~ 1e-7 kg m^2
    rotor x gear ratio ~ 150 squared) and viscous ``damping`` [N m s/rad]. Defaults
    (``kp = 40``, ``torque_limit = 3``) are those of a mid-size hobby servo (Dynamixel MX-28
    class, 2.5-3 N m stall) and keep a 2-3 kg robot standing on three legs with a sag of a
    few milliradians: the femur of a tripod leg carries about ``(m g / 3) * 0.1 m ≈ 0.8 N m``,
    i.e. 0.02 rad of deflection at ``kp = 40``, well below saturation.

Terrain
    A MuJoCo ``hfield`` sampled from ``terrain.heightfield`` over ``region`` at
    ``hfield_resolution`` (default 1 cm). The sample grid is offset by half a resolution
    (samples at ``(k + 1/2) * resolution``) so that the 1-resolution-wide ramps a heightfield
    puts at every height discontinuity are centred on the boundaries of cells laid out on
    a lattice through the origin (forbidden cells have a corner at the origin): the solid
    region seen by MuJoCo differs from ``terrain.solid`` by at most ``resolution / 2``.
    Holes are pits ``terrain.hole_depth`` (0.3 m) deep; with 1 cm sampling a 4 cm forbidden
    cell is a pit 3 cm wide at the floor, 4 cm wide at mid-depth and 5 cm at the rim, into
    which a 1 cm foot sphere drops. Solid cells are *not* boxes: a box per solid cell would
    be ~ 10^4 geoms over a 6 m square, while the heightfield gives a near-vertical wall
    (0.3 m over 1 cm) at a fraction of the collision cost. Step risers become 1 cm ramps.

Drawn terrain
    The colliding heightfield is in geom group 3, which MuJoCo's default visual options
    hide; two non-colliding copies are drawn instead (:class:`VisualTerrain`): a 1.6 m
    patch at the collision resolution that the video recorder keeps under the robot, and a
    5 cm far field with the patch carved out. Drawing the 1 cm field of a 7 m x 7 m region
    costs ~0.5 s a frame with Mesa's software OpenGL; the two copies ~0.09 s at 640 x 360.

Contacts and integration
    ``solref = (0.005, 1)`` (5 ms time constant, critically damped; MuJoCo's floor is two
    time steps), ``solimp = (0.95, 0.99, 0.001)`` (stiff: ~ 1 mm penetration under load),
    sliding friction ``friction`` (1.0) on feet and ground, elliptic friction cones with
    ``impratio = 10`` (the stiff tangential response that stops standing feet from creeping),
    ``implicitfast`` integrator at ``physics_dt``. MuJoCo's native CCD is disabled (libccd
    is used): in MuJoCo 4.0.1 native CCD produces wrong box-heightfield contacts that fling
    a fallen body box into the air; with libccd the same fall comes to rest. Robot geoms
    collide only with the terrain (no self-collision: neighbouring workspaces are checked
    not to overlap).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass

if not os.environ.get("DISPLAY"):
    # Offscreen rendering (freegait.video) needs a headless GL backend chosen before import.
    os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np

from freegait.errors import ConfigError
from freegait.robot.model import RobotModel

#: Name of the free-floating body.
TORSO = "torso"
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
#: Side [m] of a checker square of the drawn ground.
CHECKER = 0.1
#: The far field is drawn this much [m] lower where the patch covers it.
VISUAL_FAR_DROP = 0.02

# Collision bits: robot geoms (type 2) touch only terrain geoms (affinity 2), never each other.
_ROBOT_CONTYPE, _ROBOT_CONAFFINITY = 2, 1
_TERRAIN_CONTYPE, _TERRAIN_CONAFFINITY = 1, 2


@dataclass(frozen=True)
class PhysicsParams:
    """Physical parameters of the generated model (see the module docstring for the reasons).

    Attributes:
        kp: servo stiffness [N m/rad].
        dampratio: servo damping ratio (1 = critical, from the joint inertia at q = 0).
        torque_limit: servo torque limit [N m].
        armature: reflected rotor inertia per joint [kg m^2].
        joint_damping: viscous joint damping [N m s/rad].
        friction: sliding friction coefficient of feet and ground.
        foot_radius: radius [m] of the foot sphere (centred on the FK foot point).
        solref: contact ``(timeconst [s], dampratio)``.
        solimp: contact impedance ``(dmin, dmax, width [m])``.
        impratio: ratio of frictional to normal constraint impedance (elliptic cones).
        touch_cone: half-angle [rad] of the cone about the body's -z axis within which a
            contact on the foot sphere is felt by the foot's touch sensor (the sole; about
            40 deg by default): a foot resting on the rim of a pit or pushed against its wall
            feels nothing (module docstring, "Foot sensing").
    """

    kp: float = 40.0
    dampratio: float = 1.0
    torque_limit: float = 3.0
    armature: float = 0.002
    joint_damping: float = 0.05
    friction: float = 1.0
    foot_radius: float = 0.01
    solref: tuple[float, float] = (0.005, 1.0)
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)
    impratio: float = 10.0
    touch_cone: float = 0.7

    def __post_init__(self) -> None:
        for name in ("kp", "dampratio", "torque_limit", "friction", "foot_radius", "impratio"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ConfigError(f"sim.{name}", f"must be a finite number > 0, got {value!r}")
        for name in ("armature", "joint_damping"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ConfigError(f"sim.{name}", f"must be a finite number >= 0, got {value!r}")
        cone = self.touch_cone
        if not isinstance(cone, (int, float)) or not 0.05 <= cone <= 1.5:
            raise ConfigError("sim.touch_cone", f"must be in [0.05, 1.5] rad, got {cone!r}")


def _check_region(region: Sequence[float], resolution: float) -> tuple[float, float, float, float]:
    if len(region) != 4:
        raise ConfigError(
            "sim.region", f"must be (x_min, x_max, y_min, y_max) in m, got {region!r}"
        )
    x0, x1, y0, y1 = (float(v) for v in region)
    if not all(math.isfinite(v) for v in (x0, x1, y0, y1)) or x1 <= x0 or y1 <= y0:
        raise ConfigError(
            "sim.region", f"need finite x_min < x_max and y_min < y_max, got {region!r}"
        )
    if not math.isfinite(resolution) or resolution <= 0:
        raise ConfigError("sim.hfield_resolution", f"must be > 0 m, got {resolution!r}")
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


def _yaw_quat(yaw: float) -> list[float]:
    return [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]


def _add_terrain(
    spec: mujoco.MjSpec,
    terrain: object,
    region: tuple[float, float, float, float],
    resolution: float,
    friction: float,
    solref: tuple[float, float],
    solimp: tuple[float, float, float],
) -> None:
    x0, x1, y0, y1 = region
    # Samples at (k + 1/2) * resolution: ramps centred on lattice boundaries (module doc).
    half = 0.5 * resolution
    sx0 = (math.floor((x0 - half) / resolution) + 0.5) * resolution
    sy0 = (math.floor((y0 - half) / resolution) + 0.5) * resolution
    sx1 = (math.ceil((x1 - half) / resolution) + 0.5) * resolution
    sy1 = (math.ceil((y1 - half) / resolution) + 0.5) * resolution
    hf = terrain.heightfield(sx0, sx1, sy0, sy1, resolution)  # type: ignore[attr-defined]
    h = np.asarray(hf.heights, dtype=float)
    if not np.all(np.isfinite(h)):
        raise ConfigError("terrain", "heightfield has non-finite heights")
    lo, hi = float(h.min()), float(h.max())
    span = hi - lo
    if span < 1e-9:
        # MuJoCo normalises the data to [0, 1]; a flat field becomes zeros at elevation lo.
        data = np.zeros_like(h)
        span = 1e-6
    else:
        data = (h - lo) / span
    asset = spec.add_hfield()
    asset.name = TERRAIN_GEOM
    asset.nrow, asset.ncol = hf.ny, hf.nx
    rx = 0.5 * (hf.x_max - hf.x_min)
    ry = 0.5 * (hf.y_max - hf.y_min)
    # size = (radius x, radius y, elevation z, base depth below the lowest sample).
    asset.size = [rx, ry, span, 0.1]
    asset.userdata = data.ravel().astype(np.float32).tolist()

    tex = spec.add_texture()
    tex.name = "ground_tex"
    tex.type = mujoco.mjtTexture.mjTEXTURE_2D
    tex.builtin = mujoco.mjtBuiltin.mjBUILTIN_CHECKER
    tex.width = tex.height = 256
    tex.rgb1 = [0.62, 0.60, 0.55]
    tex.rgb2 = [0.45, 0.44, 0.40]
    mat = spec.add_material()
    mat.name = "ground_mat"
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "ground_tex"
    mat.texrepeat = [2.0 * rx / 0.2, 2.0 * ry / 0.2]  # 10 cm checker squares
    mat.reflectance = 0.05

    geom = spec.worldbody.add_geom()
    geom.name = TERRAIN_GEOM
    geom.type = mujoco.mjtGeom.mjGEOM_HFIELD
    geom.hfieldname = TERRAIN_GEOM
    geom.pos = [hf.x_min + rx, hf.y_min + ry, lo]
    geom.material = "ground_mat"
    geom.contype, geom.conaffinity = _TERRAIN_CONTYPE, _TERRAIN_CONAFFINITY
    geom.friction = [friction, 0.005, 0.0001]
    geom.solref = list(solref)
    geom.solimp = [*solimp, 0.5, 2.0]
    geom.condim = 3
    geom.group = COLLISION_GROUP  # not drawn: the visual copies below are
    _add_visual_terrain(spec, terrain, (sx0, sx1, sy0, sy1), resolution, lo, span)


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
    near_size = min(VISUAL_NEAR_SIZE, sx1 - sx0, sy1 - sy0)
    near_size = max(2, round(near_size / resolution)) * resolution
    view = VisualTerrain(lo=lo, span=span, resolution=resolution, near_size=near_size,
                         far_resolution=far_res, far_origin=(fx0, fy0),
                         far_shape=far.shape)
    x0, y0 = view.near_corner(0.0, 0.0)
    base, scale = _visual_scale(lo, span)
    _add_hfield_geom(spec, VISUAL_NEAR, x0, y0, resolution, view.near_data(terrain, x0, y0),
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
    _, _, res, _, _ = grid(TERRAIN_GEOM)
    _, _, _, _, near_n = grid(VISUAL_NEAR)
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


def _robot_geom(body: mujoco.MjsBody, name: str, rgba: Sequence[float],
                friction: float, solref: tuple[float, float],
                solimp: tuple[float, float, float]) -> mujoco.MjsGeom:
    g = body.add_geom()
    g.name = name
    g.rgba = list(rgba)
    g.contype, g.conaffinity = _ROBOT_CONTYPE, _ROBOT_CONAFFINITY
    g.friction = [friction, 0.005, 0.0001]
    g.solref = list(solref)
    g.solimp = [*solimp, 0.5, 2.0]
    g.condim = 3
    return g


def build_spec(
    robot: RobotModel,
    terrain: object,
    *,
    region: Sequence[float] = (-3.0, 3.0, -3.0, 3.0),
    physics_dt: float = 0.002,
    hfield_resolution: float = 0.01,
    params: PhysicsParams | None = None,
) -> mujoco.MjSpec:
    """The :class:`mujoco.MjSpec` of ``robot`` on ``terrain`` (see :func:`build_model`)."""
    p = params if params is not None else PhysicsParams()
    if not isinstance(physics_dt, (int, float)) or not math.isfinite(physics_dt) or physics_dt <= 0:
        raise ConfigError("sim.physics_dt", f"must be a finite number > 0 s, got {physics_dt!r}")
    reg = _check_region(region, hfield_resolution)

    spec = mujoco.MjSpec()
    spec.modelname = f"freegait_{robot.name}"
    spec.option.timestep = float(physics_dt)
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = p.impratio
    spec.option.iterations = 50
    spec.option.ls_iterations = 20
    # MuJoCo 4.0's native CCD gives wrong box-heightfield contacts (a body box landing on
    # the heightfield is thrown metres into the air); libccd (MPR) behaves.
    native_ccd = getattr(mujoco.mjtDisableBit, "mjDSBL_NATIVECCD", None)
    if native_ccd is not None:
        spec.option.disableflags |= native_ccd
    spec.compiler.degree = False  # joint ranges in rad
    spec.compiler.boundmass = 1e-4  # a massless link still gets a valid inertia
    spec.compiler.boundinertia = 1e-8
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    spec.visual.quality.shadowsize = 2048

    sky = spec.add_texture()
    sky.name = "sky"
    sky.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
    sky.builtin = mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
    sky.width = sky.height = 256
    sky.rgb1 = [0.55, 0.70, 0.90]
    sky.rgb2 = [0.95, 0.95, 1.0]

    light = spec.worldbody.add_light()
    light.name = "sun"
    light.pos = [0.0, 0.0, 4.0]
    light.dir = [0.3, 0.2, -1.0]
    light.castshadow = True
    light.diffuse = [0.7, 0.7, 0.7]

    _add_terrain(spec, terrain, reg, hfield_resolution, p.friction, p.solref, p.solimp)

    torso = spec.worldbody.add_body()
    torso.name = TORSO
    torso.pos = [0.0, 0.0, robot.standing_height + p.foot_radius]
    torso.add_freejoint().name = "root"
    box = _robot_geom(torso, TORSO, (0.25, 0.35, 0.55, 1.0), p.friction, p.solref, p.solimp)
    box.type = mujoco.mjtGeom.mjGEOM_BOX
    box.size = [robot.body_length / 2, robot.body_width / 2, robot.body_height / 2]
    box.mass = robot.body_mass
    imu = torso.add_site()
    imu.name = "imu"
    imu.size = [0.005, 0.005, 0.005]
    imu.rgba = [1, 0, 0, 0]
    # A heading marker (visual only): a small box at the front of the body.
    nose = torso.add_geom()
    nose.name = "nose"
    nose.type = mujoco.mjtGeom.mjGEOM_BOX
    nose.size = [0.01, robot.body_width / 4, robot.body_height / 2 + 0.002]
    nose.pos = [robot.body_length / 2 - 0.01, 0.0, 0.0]
    nose.rgba = [0.9, 0.5, 0.1, 1.0]
    nose.contype = nose.conaffinity = 0
    nose.mass = 0.0

    link_radius = {"coxa": 0.012, "femur": 0.010, "tibia": 0.008}
    colours = {"coxa": (0.3, 0.3, 0.3, 1), "femur": (0.75, 0.75, 0.78, 1),
               "tibia": (0.55, 0.55, 0.6, 1)}
    q_ref, _ = robot.ik(robot.references_in_body)
    for index, spec_leg in enumerate(robot.legs):
        leg = spec_leg.geometry
        parent = torso
        links = (
            ("coxa", 0, leg.coxa, leg.coxa_mass, [0.0, 0.0, 1.0], list(leg.mount_in_body),
             _yaw_quat(leg.mount_yaw)),
            ("femur", 1, leg.femur, leg.femur_mass, [0.0, -1.0, 0.0], [leg.coxa, 0.0, 0.0],
             [1.0, 0.0, 0.0, 0.0]),
            ("tibia", 2, leg.tibia, leg.tibia_mass, [0.0, 1.0, 0.0], None,
             [1.0, 0.0, 0.0, 0.0]),
        )
        prev_length = 0.0
        for link, k, length, mass, axis, pos, quat in links:
            body = parent.add_body()
            body.name = f"{leg.name}_{link}"
            body.pos = pos if pos is not None else [prev_length, 0.0, 0.0]
            body.quat = quat
            joint = body.add_joint()
            joint.name = f"{leg.name}_q{k + 1}"
            joint.type = mujoco.mjtJoint.mjJNT_HINGE
            joint.axis = axis
            joint.range = [leg.q_min[k], leg.q_max[k]]
            joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
            joint.armature = p.armature
            try:  # MuJoCo 4: polynomial coefficients; MuJoCo 3: a scalar
                joint.damping = [p.joint_damping, 0.0, 0.0]
            except TypeError:
                joint.damping = p.joint_damping
            g = _robot_geom(body, f"{leg.name}_{link}", colours[link], p.friction,
                            p.solref, p.solimp)
            g.type = mujoco.mjtGeom.mjGEOM_CAPSULE
            g.fromto = [0.0, 0.0, 0.0, length, 0.0, 0.0]
            g.size = [link_radius[link], 0.0, 0.0]
            g.mass = max(mass, 0.0)
            act = spec.add_actuator()
            act.name = joint.name
            act.target = joint.name
            act.trntype = mujoco.mjtTrn.mjTRN_JOINT
            act.set_to_position(kp=p.kp, dampratio=p.dampratio)
            act.ctrlrange = [leg.q_min[k], leg.q_max[k]]
            act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
            act.forcerange = [-p.torque_limit, p.torque_limit]
            act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
            parent = body
            prev_length = length
        foot = _robot_geom(parent, f"{leg.name}_foot", (0.15, 0.15, 0.15, 1), p.friction,
                           p.solref, p.solimp)
        foot.type = mujoco.mjtGeom.mjGEOM_SPHERE
        foot.size = [p.foot_radius, 0.0, 0.0]
        foot.pos = [leg.tibia, 0.0, 0.0]
        foot.mass = 0.0
        site = parent.add_site()
        site.name = f"{leg.name}_foot"
        site.pos = [leg.tibia, 0.0, 0.0]
        site.size = [0.002, 0.002, 0.002]
        site.rgba = [0, 0, 0, 0]
        # The touch zone is the sole: a disc under the foot, upright in the body frame at the
        # reference pose, holding the points of the foot sphere within touch_cone of the
        # body's -z (module docstring, "Foot sensing").
        tilt = float(q_ref[index, 1] - q_ref[index, 2])
        r = p.foot_radius
        top = r * math.cos(p.touch_cone)  # the disc spans 1.5 r .. top below the centre
        half = 0.5 * (1.5 * r - top)
        depth = top + half
        touch = parent.add_site()
        touch.name = f"{leg.name}_touch"
        touch.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        touch.pos = [leg.tibia - depth * math.sin(tilt), 0.0, -depth * math.cos(tilt)]
        touch.quat = [math.cos(tilt / 2), 0.0, math.sin(tilt / 2), 0.0]
        touch.size = [r * math.sin(p.touch_cone), half, 0.0]
        touch.rgba = [0, 0, 0, 0]

    for spec_leg in robot.legs:
        name = spec_leg.geometry.name
        for k in range(3):
            s = spec.add_sensor()
            s.name = f"{name}_q{k + 1}_pos"
            s.type = mujoco.mjtSensor.mjSENS_JOINTPOS
            s.objtype = mujoco.mjtObj.mjOBJ_JOINT
            s.objname = f"{name}_q{k + 1}"
    for spec_leg in robot.legs:
        name = spec_leg.geometry.name
        s = spec.add_sensor()
        s.name = f"{name}_touch"
        s.type = mujoco.mjtSensor.mjSENS_TOUCH
        s.objtype = mujoco.mjtObj.mjOBJ_SITE
        s.objname = f"{name}_touch"
    for sname, stype in (("imu_quat", mujoco.mjtSensor.mjSENS_FRAMEQUAT),
                         ("imu_acc", mujoco.mjtSensor.mjSENS_ACCELEROMETER),
                         ("imu_gyro", mujoco.mjtSensor.mjSENS_GYRO)):
        s = spec.add_sensor()
        s.name = sname
        s.type = stype
        s.objtype = mujoco.mjtObj.mjOBJ_SITE
        s.objname = "imu"
    return spec


def build_model(
    robot: RobotModel,
    terrain: object,
    *,
    region: Sequence[float] = (-3.0, 3.0, -3.0, 3.0),
    physics_dt: float = 0.002,
    hfield_resolution: float = 0.01,
    params: PhysicsParams | None = None,
) -> mujoco.MjModel:
    """Compile the MuJoCo model of ``robot`` standing on ``terrain``.

    Args:
        robot: the robot model (legs, body dimensions and masses).
        terrain: any object with ``heightfield(x_min, x_max, y_min, y_max, resolution)``
            returning a :class:`~freegait.terrain.Heightfield` (a
            :class:`~freegait.terrain.Terrain`).
        region: ``(x_min, x_max, y_min, y_max)`` [m] of world the heightfield covers.
        physics_dt: MuJoCo time step [s].
        hfield_resolution: heightfield sample spacing [m].
        params: servo, contact and foot parameters (defaults: :class:`PhysicsParams`).

    Names in the compiled model: body/geom ``torso``; bodies ``<leg>_coxa|femur|tibia``;
    joints and actuators ``<leg>_q1..q3``; sites ``imu``, ``<leg>_foot``, ``<leg>_touch``;
    sensors ``<leg>_q<k>_pos``, ``<leg>_touch``, ``imu_quat``, ``imu_acc``, ``imu_gyro``;
    terrain geom ``terrain``.
    """
    spec = build_spec(robot, terrain, region=region, physics_dt=physics_dt,
                      hfield_resolution=hfield_resolution, params=params)
    model = spec.compile()
    # The compiler rescales each heightfield's data to [0, 1]; the visual copies share the
    # collision field's scale, so write their data again as meant.
    view, far = visual_terrain(model, terrain)
    place_visual_patch(model, terrain, view, far, 0.0, 0.0)
    return model


__all__ = [
    "COLLISION_GROUP",
    "TERRAIN_GEOM",
    "TORSO",
    "VISUAL_FAR",
    "VISUAL_NEAR",
    "PhysicsParams",
    "VisualTerrain",
    "build_model",
    "build_spec",
    "place_visual_patch",
    "visual_terrain",
]
