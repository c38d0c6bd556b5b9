"""Robots from URDF and MJCF: legs found, kinematics agreeing with MuJoCo's own, feet,
masses, repairs, stance, and the round trip of the built-in robots through URDF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from freegait.robot import builtin_robot  # noqa: E402
from freegait.robot.imported import load_description  # noqa: E402
from freegait.robot.loader import resolve_robot  # noqa: E402
from freegait.robot.urdf_export import write_urdf  # noqa: E402
from joint_samples import random_joints  # noqa: E402

ROOT = Path(__file__).parents[1]
MJCF = ROOT / "examples/mjcf_hexapod.xml"


@pytest.fixture(scope="module")
def phantomx(phantomx_urdf):
    return resolve_robot(str(phantomx_urdf))


@pytest.fixture(scope="module")
def mjcf():
    return resolve_robot(str(MJCF))


def _mujoco_feet(robot, q):
    """Feet [m] by MuJoCo's mj_kinematics of the description itself, body at the origin."""
    spec = robot.source.spec()
    m = spec.compile()
    d = mujoco.MjData(m)
    for i, leg in enumerate(robot.legs):
        for k, name in enumerate(leg.geometry.joint_names):
            d.qpos[m.jnt_qposadr[m.joint(name).id]] = q[i, k]
    mujoco.mj_kinematics(m, d)
    feet = []
    for leg in robot.legs:
        b = m.jnt_bodyid[m.joint(leg.geometry.joint_names[2]).id]
        feet.append(d.xpos[b] + d.xmat[b].reshape(3, 3) @ leg.geometry.foot)
    return np.array(feet)


@pytest.fixture(params=["phantomx", "mjcf"])
def described(request):
    """Each robot read from a description: the PhantomX URDF and the MJCF hexapod."""
    return request.getfixturevalue(request.param)


def test_fk_matches_mujoco_kinematics(described):
    for q in random_joints(described, 20, seed=5):
        np.testing.assert_allclose(described.fk(q), _mujoco_feet(described, q), atol=1e-9)


def test_ik_inverts_fk_inside_the_workspaces(described):
    robot = described
    ws = robot.workspaces
    rng = np.random.default_rng(2)
    for _ in range(20):
        r = ws.radius * np.sqrt(rng.random(robot.n_legs))
        a = rng.random(robot.n_legs) * 2 * np.pi
        dz = (rng.random(robot.n_legs) - 0.5) * ws.z_below
        feet = ws.centre + np.stack([r * np.cos(a), r * np.sin(a), dz], axis=1)
        q, ok = robot.ik(feet)
        assert ok.all()
        np.testing.assert_allclose(robot.fk(q), feet, atol=1e-9)


def test_jacobian_matches_finite_differences(phantomx):
    arr = phantomx.leg_arrays
    q = 0.5 * (arr.q_min + arr.q_max) + 0.2
    _, jac = arr.fk_jacobian(q)
    h = 1e-6
    for k in range(3):
        dq = np.zeros_like(q)
        dq[:, k] = h
        fd = (arr.fk(q + dq) - arr.fk(q - dq)) / (2 * h)
        np.testing.assert_allclose(jac[:, :, k], fd, atol=1e-8)


def test_unreachable_foot_is_flagged(phantomx):
    feet = phantomx.references_in_body.copy()
    feet[0] += [0.5, 0.0, 0.0]
    _, ok = phantomx.ik(feet)
    assert not ok[0] and ok[1:].all()


def test_phantomx_legs_lengths_feet_and_ring(phantomx):
    assert phantomx.leg_names == ("rf", "lf", "lm", "lr", "rr", "rm")
    for spec in phantomx.legs:
        leg = spec.geometry
        coxa, femur, tibia = leg.link_lengths
        assert coxa == pytest.approx(0.052, abs=0.003)  # published 0.052
        assert femur == pytest.approx(0.065, abs=0.003)  # published 0.065
        # Knee axis to the far end of the tibia mesh (the published 0.133 m is shorter).
        assert 0.133 < tibia < 0.17
        assert leg.foot_source.startswith("far end of mesh tibia_")
        assert leg.joint_names[0] == f"j_c1_{leg.name}"
        np.testing.assert_allclose(leg.effort, 2.8)
        np.testing.assert_allclose(leg.velocity, 5.6548668)
    assert phantomx.body_mass == pytest.approx(0.97559947)
    assert phantomx.total_mass == pytest.approx(0.97559947 + 24 * 0.024357719)


def test_phantomx_warnings_once_each(capsys, phantomx_urdf):
    load_description(phantomx_urdf)
    err = capsys.readouterr().err.splitlines()
    assert sum("mesh package://phantomx_description/meshes/body.STL not found" in e
               for e in err) == 1
    inertia = [e for e in err if ": inertia " in e]
    assert len(inertia) == 25  # the body and 4 links on each of 6 legs
    assert any("link MP_BODY: inertia" in e for e in inertia)
    assert sum("not in ring order" in e for e in err) == 1


def test_phantomx_repaired_inertias_are_plausible(phantomx):
    m = phantomx.source.spec().compile()
    body = m.body("MP_BODY")
    assert 1e-4 < body.inertia.sum() < 0.05  # was 14.8 kg m^2 as stated
    i = np.sort(m.body_inertia[1:], axis=1)
    assert np.all(i[:, 0] + i[:, 1] >= i[:, 2] * (1 - 1e-9))


def test_mjcf_feet_are_its_sites_and_signs_differ(mjcf):
    assert mjcf.leg_names == ("lf", "lm", "lr", "rr", "rm", "rf")
    left, right = mjcf.legs[0].geometry, mjcf.legs[-1].geometry
    assert left.foot_source == "site lf_foot"
    assert left.axis[0, 2] == -right.axis[0, 2]  # coxa axes of opposite sign


def test_stance_overrides(tmp_path):
    robot = load_description(MJCF, {"standing_height": 0.07, "workspace_radius": 0.03})
    assert robot.standing_height == pytest.approx(0.07)
    np.testing.assert_allclose(robot.workspaces.radius, 0.03)


def test_phantomx_example_stands_as_its_scenario_says(phantomx_urdf):
    """examples/phantomx.toml's [robot] overrides reach the robot: every reference foot
    0.14 m under the body and 0.14 m from its mount seen from above, and the rim of its
    workspace cylinder (top, middle, bottom) reachable through the legs' own IK."""
    from freegait.scenario import load_scenario

    robot = load_scenario(ROOT / "examples/phantomx.toml").build_robot()
    refs = np.asarray(robot.references_in_body)
    mounts = np.array([leg.geometry.mount_in_body for leg in robot.legs])
    np.testing.assert_allclose(refs[:, 2], -0.14, atol=1e-12)
    np.testing.assert_allclose(np.hypot(*(refs - mounts)[:, :2].T), 0.14, atol=1e-12)
    ws = robot.workspaces
    for dz in (-ws.z_below, np.zeros(len(refs)), ws.z_above):
        for t in np.linspace(0.0, 2 * np.pi, 12, endpoint=False):
            pts = refs + np.stack([ws.radius * np.cos(t), ws.radius * np.sin(t), dz], axis=-1)
            _, ok = robot.ik(pts)
            assert ok.all(), (t, dz)


@pytest.mark.parametrize("name", ["hexapod", "octopod", "quadruped"])
def test_builtin_round_trip_through_urdf(name, tmp_path):
    robot = builtin_robot(name)
    path = tmp_path / f"{name}.urdf"
    write_urdf(robot, path)
    back = load_description(path)
    assert back.leg_names == robot.leg_names
    assert back.total_mass == pytest.approx(robot.total_mass, rel=1e-12)
    for q in random_joints(robot, 20, seed=7):
        np.testing.assert_allclose(back.fk(q), robot.fk(q), atol=1e-9)
        np.testing.assert_allclose(back.com_in_body(q), robot.com_in_body(q), atol=1e-9)
    q, ok = robot.ik(robot.references_in_body)
    q_back, ok_back = back.ik(robot.references_in_body)
    assert ok.all() and ok_back.all()
    np.testing.assert_allclose(q_back, q, atol=1e-9)


def test_unreadable_mesh_formats_become_boxes_with_one_warning(tmp_path, capsys):
    from robot_urdf import hexapod_urdf

    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "shin.dae").write_text("<COLLADA/>")
    mesh = '<visual><geometry><mesh filename="meshes/shin.dae"/></geometry></visual>'
    text = hexapod_urdf().replace('<link name="L1_link3">', f'<link name="L1_link3">{mesh}', 1)
    (tmp_path / "r.urdf").write_text(text)
    robot = load_description(tmp_path / "r.urdf")
    assert capsys.readouterr().err == (
        "freegait: warning: r.urdf: mesh meshes/shin.dae is not STL/OBJ/MSH; a box stands in "
        "for it on L1_link3\n")
    spec = robot.source.spec()
    assert not list(spec.meshes)
    assert sum(g.type == mujoco.mjtGeom.mjGEOM_BOX for g in spec.body("L1_link3").geoms) == 2
