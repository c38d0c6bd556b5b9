"""Descriptions written to common ROS conventions: a frame-only root link (``base_footprint``,
a ``dummy`` link for KDL) and branches that are not legs (sensor mounts, grippers)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from freegait.robot.imported import load_description
from joint_samples import random_joints
from robot_urdf import hexapod_urdf

FRAME_ROOT = ('<link name="base_footprint"/><joint name="footprint_joint" type="fixed">'
              '<parent link="base_footprint"/><child link="body"/>'
              '<origin xyz="0.01 0 0.1" rpy="0 0 0.3"/></joint>')
INERTIAL = ('<inertial><mass value="{m}"/><inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" '
            'ixz="0" iyz="0"/></inertial>')


def _with_root(text: str, root: str) -> str:
    return text.replace('<robot name="testbot">', f'<robot name="testbot">{root}', 1)


def _with_branches(text: str, branches: str) -> str:
    return text.replace("</robot>", f"{branches}</robot>", 1)


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    path = tmp_path_factory.mktemp("plain") / "plain.urdf"
    path.write_text(hexapod_urdf())
    return load_description(path)


def test_frame_only_root_link_is_dropped(plain, tmp_path):
    """The body frame is the body's own link: the same legs, kinematics, masses and stance
    as the description without the frame-only root above it (its offset and yaw ignored)."""
    path = tmp_path / "footprint.urdf"
    path.write_text(_with_root(hexapod_urdf(), FRAME_ROOT))
    robot = load_description(path)
    assert robot.leg_names == plain.leg_names
    assert robot.total_mass == pytest.approx(plain.total_mass, rel=1e-12)
    assert robot.standing_height == pytest.approx(plain.standing_height, rel=1e-12)
    for q in random_joints(plain, 10, seed=3):
        np.testing.assert_allclose(robot.fk(q), plain.fk(q), atol=1e-12)
    assert "base_footprint" not in [b.name for b in robot.source.spec().bodies]


def test_root_link_with_mass_stays_the_body_frame(tmp_path):
    """A root that has mass is part of the body, not a frame: it is kept, and the body frame
    is its own (the legs' mounts are seen 0.1 m above it)."""
    root = FRAME_ROOT.replace('<link name="base_footprint"/>',
                              f'<link name="base_footprint">{INERTIAL.format(m=0.2)}</link>')
    path = tmp_path / "heavy_root.urdf"
    path.write_text(_with_root(hexapod_urdf(femur=0.2, tibia=0.3), root))
    robot = load_description(path)
    mounts = np.array([leg.geometry.mount_in_body for leg in robot.legs])
    np.testing.assert_allclose(mounts[:, 2], 0.1, atol=1e-12)


def test_short_branches_that_are_not_legs_are_left_out_with_a_note(plain, tmp_path, capsys):
    """A camera fixed to the body, a spinning lidar (continuous joint) and a one-joint
    gripper finger hang from the body; the six legs are found as without them."""
    lidar = (f'<link name="lidar">{INERTIAL.format(m=0.05)}</link>'
             '<joint name="lidar_spin" type="continuous"><parent link="body"/>'
             '<child link="lidar"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/></joint>')
    camera = (f'<link name="camera">{INERTIAL.format(m=0.01)}</link>'
              '<joint name="camera_mount" type="fixed"><parent link="body"/>'
              '<child link="camera"/><origin xyz="0.12 0 0.03"/></joint>')
    finger = (f'<link name="finger">{INERTIAL.format(m=0.01)}</link>'
              '<joint name="finger_joint" type="revolute"><parent link="body"/>'
              '<child link="finger"/><origin xyz="0.13 0 0"/><axis xyz="0 0 1"/>'
              '<limit lower="0" upper="0.5" effort="1" velocity="1"/></joint>')
    path = tmp_path / "sensors.urdf"
    path.write_text(_with_branches(hexapod_urdf(), lidar + camera + finger))
    robot = load_description(path)
    assert robot.leg_names == plain.leg_names
    for q in random_joints(plain, 5, seed=4):
        np.testing.assert_allclose(robot.fk(q), plain.fk(q), atol=1e-12)
    assert capsys.readouterr().err.splitlines() == [
        "freegait: sensors.urdf: the branch 'lidar' (lidar_spin; 0.000 m against legs of "
        "0.240 m) is not a leg; left out",
        "freegait: sensors.urdf: the branch 'finger' (finger_joint; 0.000 m against legs of "
        "0.240 m) is not a leg; left out",
    ]


def test_a_long_branch_that_is_not_a_leg_is_an_error(tmp_path):
    """A two-joint arm as long as the legs is a wrong leg, not a sensor mount."""
    from freegait.errors import RobotModelError

    arm = (f'<link name="arm1">{INERTIAL.format(m=0.02)}</link>'
           f'<link name="arm2">{INERTIAL.format(m=0.02)}</link>'
           '<joint name="arm_j1" type="revolute"><parent link="body"/><child link="arm1"/>'
           '<origin xyz="0.12 0 0.02"/><axis xyz="0 0 1"/>'
           '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
           '<joint name="arm_j2" type="revolute"><parent link="arm1"/><child link="arm2"/>'
           '<origin xyz="0.2 0 0"/><axis xyz="0 1 0"/>'
           '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
    path = tmp_path / "arm.urdf"
    path.write_text(_with_branches(hexapod_urdf(), arm))
    with pytest.raises(RobotModelError, match=r"robot\.legs\.arm: the chain body -> arm1 -> "
                       r"arm2 has 2 actuated joints \(arm_j1, arm_j2\)"):
        load_description(path)


def test_frame_only_root_that_sets_up_is_kept(tmp_path):
    """A frame-only root whose fixed joint rolls the body (a description drawn with y up,
    turned upright by its root) keeps its frame: the body is seen rolled under it."""
    upright = hexapod_urdf().replace('<link name="body">', '<link name="cad_body">', 1)
    upright = upright.replace('<parent link="body"/>', '<parent link="cad_body"/>')
    root = ('<link name="base_link"/><joint name="upright" type="fixed">'
            '<parent link="base_link"/><child link="cad_body"/>'
            '<origin xyz="0 0 0" rpy="1e-3 0 0"/></joint>')
    path = tmp_path / "rolled.urdf"
    path.write_text(_with_root(upright, root))
    robot = load_description(path)
    mounts = np.array([leg.geometry.mount_in_body for leg in robot.legs])
    # The left front mount (0.104, 0.035, 0) of the body, rolled by 1 mrad: z = 0.035e-3.
    np.testing.assert_allclose(mounts[0, 2], 0.035 * np.sin(1e-3), atol=1e-9)


def _binary_stl(path, scale: float) -> None:
    """A tetrahedron with edges ``scale`` [file units] long, as binary STL."""
    import struct

    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float) * scale
    faces = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    out = bytearray(b"\0" * 80) + struct.pack("<I", len(faces))
    for a, b, c in faces:
        n = np.cross(v[b] - v[a], v[c] - v[a])
        out += struct.pack("<12fH", *n / np.linalg.norm(n), *v[a], *v[b], *v[c], 0)
    path.write_bytes(bytes(out))


def test_file_uri_meshes_and_their_scale_are_read(tmp_path, capsys):
    """A mesh named by a ``file://`` URI of an absolute path, in millimetres with
    ``scale="0.001 0.001 0.001"``, is found (no warning) and scaled to metres."""
    import mujoco

    mesh = tmp_path / "meshes" / "shin.stl"
    mesh.parent.mkdir()
    _binary_stl(mesh, 30.0)  # 30 mm edges
    geometry = (f'<collision><geometry><mesh filename="file://{mesh}" '
                'scale="0.001 0.001 0.001"/></geometry></collision>')
    text = hexapod_urdf().replace('<link name="L1_link3">', f'<link name="L1_link3">{geometry}', 1)
    (tmp_path / "desc").mkdir()
    path = tmp_path / "desc" / "r.urdf"
    path.write_text(text)
    robot = load_description(path)
    assert "warning" not in capsys.readouterr().err
    model = robot.source.spec().compile()
    (mesh_id,) = range(model.nmesh)
    adr, num = model.mesh_vertadr[mesh_id], model.mesh_vertnum[mesh_id]
    vert = model.mesh_vert[adr:adr + num].astype(float)
    # MuJoCo moves a mesh into its principal frame: compare distances between vertices,
    # the edges of 30 mm and the face diagonals of 30 mm * sqrt(2).
    gaps = np.linalg.norm(vert[:, None] - vert[None, :], axis=-1)[np.triu_indices(num, 1)]
    np.testing.assert_allclose([gaps.min(), gaps.max()], [0.030, 0.030 * np.sqrt(2)],
                               rtol=1e-5)
    assert model.geom_type[model.geom_dataid == mesh_id][0] == mujoco.mjtGeom.mjGEOM_MESH


def test_mjcf_base_inside_a_wrapper_body_imports_as_without_it(tmp_path):
    """An MJCF whose free-jointed base sits inside a frame-only wrapper body: the file's free
    joint is dropped wherever it is, and the legs and kinematics are those of the file
    without the wrapper."""
    from pathlib import Path

    source = Path(__file__).parents[1] / "examples/mjcf_hexapod.xml"
    plain = load_description(source)
    text = source.read_text()
    text = text.replace('<body name="chassis" pos="0 0 0.2">',
                        '<body name="robot" pos="0 0 0.2"><body name="chassis">', 1)
    cut = text.rindex("</worldbody>")
    path = tmp_path / "wrapped.xml"
    path.write_text(text[:cut] + "</body>\n" + text[cut:])
    robot = load_description(path)
    assert robot.leg_names == plain.leg_names
    for q in random_joints(plain, 5, seed=5):
        np.testing.assert_allclose(robot.fk(q), plain.fk(q), atol=1e-12)
