import math

import numpy as np
import pytest

from freegait.command import DrivingCommand
from freegait.controller.aep import intended_aep, lag, max_stroke
from freegait.geometry import move_points_planar
from freegait.robot import hexapod

ROBOT = hexapod()
REFS = ROBOT.references_in_body
RADIUS = ROBOT.workspaces.radius
L = ROBOT.characteristic_length
COMMANDS = [
    DrivingCommand(),
    DrivingCommand(radius=0.5),
    DrivingCommand(radius=-0.3, crab=0.4),
    DrivingCommand(crab=math.pi / 2),
    DrivingCommand(radius=0.0),
    DrivingCommand(radius=0.12, crab=1.0),
]


@pytest.mark.parametrize("command", COMMANDS)
def test_stroke_is_largest_arc_inside_workspaces(command):
    """Brute force: sample the arcs of length u and find where one first leaves its circle."""
    twist = command.twist(L)
    stroke = max_stroke(REFS[:, :2], RADIUS, twist)

    def worst_excess(u):
        ts = np.linspace(-u / 2, u / 2, 401)
        worst = -np.inf
        for t in ts:
            pts = move_points_planar(REFS[:, :2], twist, t)
            worst = max(worst, float(np.max(np.hypot(*(pts - REFS[:, :2]).T) - RADIUS)))
        return worst

    assert worst_excess(stroke * 0.999) <= 1e-9
    assert worst_excess(stroke * 1.01) > 0


@pytest.mark.parametrize("command", COMMANDS)
def test_aep_is_half_stroke_ahead(command):
    twist = command.twist(L)
    stroke = 0.9 * max_stroke(REFS[:, :2], RADIUS, twist)
    aep = intended_aep(REFS, twist, stroke)
    np.testing.assert_allclose(lag(aep[:, :2], REFS[:, :2], twist), -stroke / 2, atol=1e-9)
    np.testing.assert_allclose(aep[:, 2], REFS[:, 2])
    # All legs turn by the same angle about the turning centre (eq. 2).
    if math.isfinite(command.radius):
        o = np.array(command.turning_centre)
        a = np.arctan2(*(aep[:, :2] - o).T[::-1]) - np.arctan2(*(REFS[:, :2] - o).T[::-1])
        a = (a + np.pi) % (2 * np.pi) - np.pi
        np.testing.assert_allclose(a, a[0], atol=1e-9)


def test_stroke_continuous_near_straight_and_spot():
    straight = max_stroke(REFS[:, :2], RADIUS, DrivingCommand().twist(L))
    near = max_stroke(REFS[:, :2], RADIUS, DrivingCommand(radius=1e8).twist(L))
    assert near == pytest.approx(straight, rel=1e-6)
    spot = max_stroke(REFS[:, :2], RADIUS, DrivingCommand(radius=0.0).twist(L))
    near_spot = max_stroke(REFS[:, :2], RADIUS, DrivingCommand(radius=1e-8).twist(L))
    assert near_spot == pytest.approx(spot, rel=1e-6)
    # Straight: every foot moves 1 m per metre of progress, the chord is the diameter.
    assert straight == pytest.approx(2 * RADIUS.min())
