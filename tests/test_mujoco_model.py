"""The generated MuJoCo model: compiles, has the robot's masses, limits and kinematics, and
its heightfield reproduces the terrain (including holes)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from freegait.errors import ConfigError  # noqa: E402
from freegait.robot import builtin_robot  # noqa: E402
from freegait.sim.mujoco_model import COLLISION_GROUP, PhysicsParams, build_model  # noqa: E402
from freegait.terrain import make_terrain  # noqa: E402
from joint_samples import random_joints  # noqa: E402

ROBOTS = ("hexapod", "octopod", "quadruped")
SMALL = (-1.0, 1.0, -1.0, 1.0)


def _set_joints(model, data, robot, q):
    for i, leg in enumerate(robot.legs):
        for k in range(3):
            j = model.joint(f"{leg.geometry.name}_q{k + 1}")
            data.qpos[model.jnt_qposadr[j.id]] = q[i, k]


@pytest.mark.parametrize("name", ROBOTS)
def test_model_compiles_with_robot_masses_and_limits(name):
    robot = builtin_robot(name)
    m = build_model(robot, make_terrain("flat"), region=SMALL)
    n = robot.n_legs
    assert m.nu == 3 * n
    assert m.njnt == 3 * n + 1  # legs plus the free joint
    assert m.body_mass.sum() == pytest.approx(robot.total_mass, rel=1e-9)
    assert m.body("torso").mass[0] == pytest.approx(robot.body_mass)
    for leg in robot.legs:
        g = leg.geometry
        for k in range(3):
            jid = m.joint(f"{g.name}_q{k + 1}").id
            np.testing.assert_allclose(m.jnt_range[jid], [g.q_min[k], g.q_max[k]])
            aid = m.actuator(f"{g.name}_q{k + 1}").id
            np.testing.assert_allclose(m.actuator_ctrlrange[aid], [g.q_min[k], g.q_max[k]])
        assert m.body(f"{g.name}_tibia").mass[0] == pytest.approx(g.tibia_mass)
    p = PhysicsParams()
    np.testing.assert_allclose(m.actuator_forcerange, [[-p.torque_limit, p.torque_limit]] * m.nu)
    assert m.opt.timestep == 0.002
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


@pytest.mark.parametrize("name", ROBOTS)
def test_foot_sites_match_robot_fk(name):
    robot = builtin_robot(name)
    m = build_model(robot, make_terrain("flat"), region=SMALL)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(3)
    for q in random_joints(robot, 20, seed=13):
        d.qpos[:3] = rng.normal(size=3)
        quat = rng.normal(size=4)
        d.qpos[3:7] = quat / np.linalg.norm(quat)
        _set_joints(m, d, robot, q)
        mujoco.mj_kinematics(m, d)
        tb = m.body("torso").id
        R, p = d.xmat[tb].reshape(3, 3), d.xpos[tb]
        feet = np.array([d.site(f"{leg.geometry.name}_foot").xpos for leg in robot.legs])
        np.testing.assert_allclose((feet - p) @ R, robot.fk(q), atol=1e-9)
        knees = np.array([d.body(f"{leg.geometry.name}_tibia").xpos for leg in robot.legs])
        knees_fk = robot.leg_arrays.joint_points(q)[:, 2]
        np.testing.assert_allclose((knees - p) @ R, knees_fk, atol=1e-9)


def _ray_heights(m, xs, ys):
    d = mujoco.MjData(m)
    d.qpos[2] = 50.0  # robot out of the way, above the ray origins
    mujoco.mj_forward(m, d)
    gid = np.zeros(1, dtype=np.int32)
    # Only the colliding terrain (its group), not the drawn copies of it.
    groups = np.zeros(6, dtype=np.uint8)
    groups[COLLISION_GROUP] = 1
    out = []
    for x, y in zip(xs, ys, strict=True):
        dist = mujoco.mj_ray(m, d, np.array([x, y, 5.0]), np.array([0.0, 0.0, -1.0]),
                             groups, 1, -1, gid)
        assert gid[0] == m.geom("terrain").id
        out.append(5.0 - dist)
    return np.array(out)


def test_heightfield_reproduces_rough_terrain():
    terrain = make_terrain("rough", amplitude=0.04, wavelength=0.3, seed=2)
    m = build_model(builtin_robot("hexapod"), terrain, region=SMALL)
    rng = np.random.default_rng(0)
    xs, ys = rng.uniform(-0.95, 0.95, size=(2, 200))
    np.testing.assert_allclose(_ray_heights(m, xs, ys), terrain.height(xs, ys), atol=1e-3)


def test_heightfield_holes_are_pits_with_solid_ground_flat_to_the_edge():
    terrain = make_terrain("forbidden_cells", cell=0.04, density=0.3, seed=5)
    m = build_model(builtin_robot("hexapod"), terrain, region=SMALL)
    c, res = 0.04, 0.01
    i = np.arange(-20, 20)
    cx, cy = np.meshgrid((i + 0.5) * c, (i + 0.5) * c)
    cx, cy = cx.ravel(), cy.ravel()
    solid = terrain.solid(cx, cy)
    assert 0 < np.count_nonzero(~solid) < len(solid)
    # Solid cells: flat at the terrain's height up to 1 mm from each edge and corner, where
    # a cell beside them may be a hole (the ramp lies on the hole's side).
    edge = 0.5 * c - 0.001
    for dx, dy in ((0.0, 0.0), (edge, 0.0), (0.0, -edge), (-edge, edge), (edge, edge)):
        h = _ray_heights(m, cx[solid] + dx, cy[solid] + dy)
        np.testing.assert_allclose(h, terrain.height(cx[solid] + dx, cy[solid] + dy),
                                   atol=1e-6)
    # Hole cells: pits everywhere more than one resolution inside their edges.
    inner = 0.5 * c - res - 0.001
    for dx, dy in ((0.0, 0.0), (inner, 0.0), (0.0, -inner), (-inner, inner)):
        assert np.all(_ray_heights(m, cx[~solid] + dx, cy[~solid] + dy) < -0.29)
    # Beside a hole, the ramp starts at the edge: 3 mm into a hole whose neighbour is
    # solid, the ground is already 9 cm down.
    right = np.flatnonzero(~solid & terrain.solid(cx + c, cy))
    assert len(right)
    h = _ray_heights(m, cx[right] + 0.5 * c - 0.003, cy[right])
    np.testing.assert_allclose(h, -0.3 * 0.3, atol=2e-3)


def test_flat_terrain_at_height():
    terrain = make_terrain("flat", height=0.07)
    m = build_model(builtin_robot("quadruped"), terrain, region=SMALL)
    np.testing.assert_allclose(_ray_heights(m, [0.0, 0.5, -0.9], [0.0, -0.3, 0.9]), 0.07,
                               atol=1e-6)


def test_bad_parameters_raise_config_error():
    robot, terrain = builtin_robot("hexapod"), make_terrain("flat")
    with pytest.raises(ConfigError) as e:
        build_model(robot, terrain, region=(1.0, -1.0, -1.0, 1.0))
    assert e.value.field == "sim.region"
    with pytest.raises(ConfigError) as e:
        build_model(robot, terrain, physics_dt=-0.001)
    assert e.value.field == "sim.physics_dt"
    with pytest.raises(ConfigError) as e:
        build_model(robot, terrain, hfield_resolution=1e-5)
    assert e.value.field == "sim.hfield_resolution"
    with pytest.raises(ConfigError) as e:
        PhysicsParams(kp=-1.0)
    assert e.value.field == "sim.kp"
    assert math.isfinite(PhysicsParams().kp)


# ---- imported robots ----------------------------------------------------------------------
MJCF_HEXAPOD = Path(__file__).parents[1] / "examples/mjcf_hexapod.xml"


@pytest.fixture(scope="module")
def phantomx(phantomx_urdf):
    from freegait.robot.loader import resolve_robot

    return resolve_robot(str(phantomx_urdf))


def test_imported_model_has_its_masses_meshes_and_servo_limits(phantomx):
    m = build_model(phantomx, make_terrain("flat"), region=SMALL)
    assert m.nu == 18
    assert m.body("torso").subtreemass[0] == pytest.approx(phantomx.total_mass, rel=1e-5)
    assert m.nmesh >= 4  # the collision and visual meshes that exist
    assert "body" not in {m.mesh(i).name for i in range(m.nmesh)}  # the missing one
    np.testing.assert_allclose(m.actuator_forcerange, [[-2.8, 2.8]] * 18)
    p = PhysicsParams()
    jid = m.joint("rf_q2").id
    assert m.dof_damping[m.jnt_dofadr[jid]] == pytest.approx(p.joint_damping + 2.8 / 5.6548668)
    np.testing.assert_allclose(m.jnt_range[jid], [-2.6179939, 2.6179939])


def test_imported_foot_sites_match_robot_fk(phantomx):
    m = build_model(phantomx, make_terrain("flat"), region=SMALL)
    d = mujoco.MjData(m)
    for q in random_joints(phantomx, 10, seed=4):
        _set_joints(m, d, phantomx, q)
        d.qpos[:7] = [0, 0, 0, 1, 0, 0, 0]
        mujoco.mj_kinematics(m, d)
        feet = np.array([d.site_xpos[m.site(f"{n}_foot").id] for n in phantomx.leg_names])
        np.testing.assert_allclose(feet, phantomx.fk(q), atol=1e-9)


def test_imported_soles_lie_under_the_feet_at_the_reference():
    from freegait.robot.loader import resolve_robot

    robot = resolve_robot(str(MJCF_HEXAPOD))  # angles in degrees in its file
    m = build_model(robot, make_terrain("flat"), region=SMALL)
    d = mujoco.MjData(m)
    q, _ = robot.ik(robot.references_in_body)
    _set_joints(m, d, robot, q)
    d.qpos[:7] = [0, 0, 0, 1, 0, 0, 0]
    mujoco.mj_kinematics(m, d)
    for i, name in enumerate(robot.leg_names):
        for k in range(3):
            jid = m.joint(f"{name}_q{k + 1}").id
            np.testing.assert_allclose(m.jnt_range[jid], [robot.leg_arrays.q_min[i, k],
                                                          robot.leg_arrays.q_max[i, k]])
        offset = d.site_xpos[m.site(f"{name}_touch").id] - d.site_xpos[m.site(f"{name}_foot").id]
        np.testing.assert_allclose(offset[:2], 0.0, atol=1e-12)
        assert offset[2] < -0.5 * PhysicsParams().foot_radius
