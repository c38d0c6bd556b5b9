import math

import numpy as np
import pytest

from freegait.command import CommandSchedule, DrivingCommand
from freegait.errors import ConfigError

L = 0.27


def test_turning_centre_eq1():
    c = DrivingCommand(radius=0.5, crab=0.3)
    ox, oy = c.turning_centre
    assert ox == pytest.approx(-0.5 * math.sin(0.3))
    assert oy == pytest.approx(0.5 * math.cos(0.3))


def test_twist_unit_norm_and_centre():
    for radius in (0.2, -0.5, 3.0, 1e6):
        c = DrivingCommand(radius=radius, crab=0.4)
        vx, vy, w = c.twist(L)
        assert vx**2 + vy**2 + (L * w) ** 2 == pytest.approx(1.0)
        # The point with zero velocity is the turning centre of eq. 1.
        ox, oy = c.turning_centre
        assert vx - w * oy == pytest.approx(0.0, abs=1e-9)
        assert vy + w * ox == pytest.approx(0.0, abs=1e-9)


def test_twist_limits_are_continuous():
    straight = DrivingCommand(radius=math.inf, crab=0.2).twist(L)
    huge = DrivingCommand(radius=1e9, crab=0.2).twist(L)
    np.testing.assert_allclose(straight, huge, atol=1e-8)
    spot = DrivingCommand(radius=0.0).twist(L)
    tiny = DrivingCommand(radius=1e-9).twist(L)
    np.testing.assert_allclose(spot, tiny, atol=1e-8)
    assert spot[2] == pytest.approx(1 / L)
    assert DrivingCommand(radius=-0.0).twist(L)[2] == pytest.approx(-1 / L)


def test_from_twist_round_trip():
    vx, vy, wz = 0.1, 0.05, 0.4
    c = DrivingCommand.from_twist(vx, vy, wz)
    assert c.crab == pytest.approx(math.atan2(vy, vx))
    assert c.radius == pytest.approx(math.hypot(vx, vy) / wz)
    tx, ty, tw = c.twist(L)
    # Same direction of motion as the twist (proportional).
    k = math.hypot(vx, vy) / math.hypot(tx, ty)
    assert (tx * k, ty * k, tw * k) == pytest.approx((vx, vy, wz))
    # The caps reproduce the twist's speed when the controller allows more.
    rate = c.progress_rate_limit(L, speed=10.0)
    assert rate * math.hypot(tx, ty) == pytest.approx(math.hypot(vx, vy))
    assert rate * abs(tw) == pytest.approx(wz)


def test_from_twist_special_cases():
    assert DrivingCommand.from_twist(0, 0, 0).is_stop
    assert DrivingCommand.from_twist(0, 0, -1).radius == 0.0
    assert math.copysign(1, DrivingCommand.from_twist(0, 0, -1).radius) == -1
    assert math.isinf(DrivingCommand.from_twist(0.2, 0, 0).radius)
    assert DrivingCommand.stop().progress_rate_limit(L, 1.0) == 0.0


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"radius": math.nan}, "radius"),
        ({"crab": math.inf}, "crab"),
        ({"max_speed": -1.0}, "max_speed"),
    ],
)
def test_bad_command(kwargs, field):
    with pytest.raises(ConfigError) as err:
        DrivingCommand(**kwargs)
    assert err.value.field == field


def test_schedule():
    s = CommandSchedule.from_pairs([(0.0, DrivingCommand()), (2.0, DrivingCommand(radius=1.0))])
    assert s.at(1.99).radius == math.inf
    assert s.at(2.0).radius == 1.0
    assert s.index_at(5.0) == 1
    with pytest.raises(ConfigError):
        CommandSchedule.from_pairs([(1.0, DrivingCommand())])
    with pytest.raises(ConfigError):
        CommandSchedule.from_pairs([(0.0, DrivingCommand()), (0.0, DrivingCommand())])


def test_spot_turns_of_opposite_directions_are_different_commands():
    ccw, cw = DrivingCommand(radius=0.0), DrivingCommand(radius=-0.0)
    assert ccw != cw and ccw == DrivingCommand(radius=0.0)
    assert hash(ccw) == hash(DrivingCommand(radius=0.0))
    assert DrivingCommand.from_twist(0.0, 0.0, 0.3) != DrivingCommand.from_twist(0.0, 0.0, -0.3)
    assert DrivingCommand(radius=math.inf) != DrivingCommand(radius=-math.inf)
    assert len({ccw, cw, DrivingCommand(radius=0.0)}) == 2
