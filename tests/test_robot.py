import numpy as np
import pytest

from freegait.errors import RobotModelError
from freegait.robot import BUILTIN_ROBOTS, LegSpec, RobotModel, builtin_robot, hexapod

ROBOTS = sorted(BUILTIN_ROBOTS)


@pytest.mark.parametrize("name", ROBOTS)
def test_ik_fk_round_trip(name):
    robot = builtin_robot(name)
    rng = np.random.default_rng(0)
    arrays = robot.leg_arrays
    checked = 0
    while checked < 200:
        q = rng.uniform(arrays.q_min, arrays.q_max)
        q[:, 2] = rng.uniform(0.2, 2.6, robot.n_legs)  # away from the straight-knee singularity
        feet = robot.fk(q)
        # The IK branch: foot in front of the coxa axis (the only side a leg stands on).
        ahead = np.hypot(*(feet[:, :2] - arrays.mount[:, :2]).T) > arrays.coxa + 0.01
        along = np.cos(arrays.yaw + q[:, 0]) * (feet[:, 0] - arrays.mount[:, 0]) + np.sin(
            arrays.yaw + q[:, 0]
        ) * (feet[:, 1] - arrays.mount[:, 1])
        if not np.all(ahead & (along > arrays.coxa + 0.01)):
            continue
        checked += 1
        q_back, ok = robot.ik(feet)
        assert ok.all()
        np.testing.assert_allclose(q_back, q, atol=1e-9)


@pytest.mark.parametrize("name", ROBOTS)
def test_workspace_reachable_and_ring(name):
    robot = builtin_robot(name)
    rng = np.random.default_rng(1)
    ws = robot.workspaces
    for _ in range(200):
        # Random points inside each cylinder are all reachable.
        a = rng.uniform(0, 2 * np.pi, robot.n_legs)
        r = ws.radius * np.sqrt(rng.uniform(0, 1, robot.n_legs))
        z = rng.uniform(-ws.z_below, ws.z_above)
        pts = ws.centre + np.stack([r * np.cos(a), r * np.sin(a), z], axis=1)
        assert ws.contains(pts).all()
        _, ok = robot.ik(pts)
        assert ok.all()
    # Ring neighbours: each leg is a neighbour of its neighbours.
    nb = robot.neighbours
    for i in range(robot.n_legs):
        for j in nb[i]:
            assert i in nb[j]


def test_hexapod_ring_order_and_tripods():
    robot = hexapod()
    assert robot.leg_names == ("L1", "L2", "L3", "R3", "R2", "R1")
    refs = robot.references_in_body
    # Alternate legs of the ring: L1, L3, R2 form a tripod around the body centre.
    tripod = refs[[0, 2, 4], :2]
    from freegait.stability import convex_hull, polygon_margin

    assert polygon_margin((0.0, 0.0), convex_hull(tripod)) > 0.05


def test_com_is_mass_weighted():
    robot = hexapod()
    q, _ = robot.ik(robot.references_in_body)
    com = robot.com_in_body(q)
    # Symmetric robot: the centre of mass lies on the x-z plane, below the mounts.
    assert abs(com[1]) < 1e-12
    assert com[2] < 0


def _leg(spec: LegSpec, **changes) -> LegSpec:
    from dataclasses import replace

    return replace(spec, **changes)


def test_impossible_robot_names_the_leg():
    robot = hexapod()
    legs = list(robot.legs)
    legs[1] = _leg(legs[1], reference_in_body=(0.0, 0.6, -0.1))
    with pytest.raises(RobotModelError) as err:
        RobotModel(name="bad", legs=tuple(legs))
    assert "L2" in str(err.value)


def test_workspace_too_big_names_the_leg():
    robot = hexapod()
    legs = list(robot.legs)
    legs[4] = _leg(legs[4], workspace_below=0.2)
    with pytest.raises(RobotModelError) as err:
        RobotModel(name="bad", legs=tuple(legs))
    assert "R2" in str(err.value)


def test_odd_leg_count_refused():
    robot = hexapod()
    with pytest.raises(RobotModelError):
        RobotModel(name="bad", legs=robot.legs[:5])
