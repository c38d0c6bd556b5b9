"""Build the MuJoCo model of a :class:`~freegait.robot.RobotModel` on a terrain, via ``MjSpec``.

Everything is generated from the robot model and the terrain object, so there is no second,
hand-written description of the robot that could drift out of step with the kinematics.

The pieces live in three modules: :mod:`freegait.sim.mujoco_robot` (body, legs, servos,
sensors), :mod:`freegait.sim.mujoco_terrain` (heightfields) and
:mod:`freegait.sim.mujoco_params` (:class:`PhysicsParams`); this module puts them together.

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

import os
from collections.abc import Sequence

if not os.environ.get("DISPLAY"):
    # Offscreen rendering (freegait.video) needs a headless GL backend chosen before import.
    os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco

from freegait import validation
from freegait.robot.model import RobotModel
from freegait.sim.mujoco_import import add_imported_robot
from freegait.sim.mujoco_params import PhysicsParams
from freegait.sim.mujoco_parts import builtin_texture
from freegait.sim.mujoco_robot import TORSO, add_robot, add_sensors
from freegait.sim.mujoco_terrain import (
    CHECKER,
    COLLISION_GROUP,
    TERRAIN_GEOM,
    VISUAL_FAR,
    VISUAL_NEAR,
    VisualTerrain,
    add_terrain,
    check_region,
    place_visual_patch,
    visual_terrain,
)


def _add_sky_and_light(spec: mujoco.MjSpec) -> None:
    builtin_texture(spec, "sky", mujoco.mjtTexture.mjTEXTURE_SKYBOX,
                    mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, (0.55, 0.70, 0.90), (0.95, 0.95, 1.0))

    light = spec.worldbody.add_light()
    light.name = "sun"
    light.pos = [0.0, 0.0, 4.0]
    light.dir = [0.3, 0.2, -1.0]
    light.castshadow = True
    light.diffuse = [0.7, 0.7, 0.7]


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
    validation.real(physics_dt, "sim.physics_dt", lo=0.0, lo_open=True, unit="s")
    reg = check_region(region, hfield_resolution)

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

    _add_sky_and_light(spec)
    add_terrain(spec, terrain, reg, hfield_resolution, p.friction, p.solref, p.solimp)
    if robot.source is not None:
        add_imported_robot(spec, robot, p)
    else:
        add_robot(spec, robot, p)
    add_sensors(spec, robot)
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
    "CHECKER",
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

