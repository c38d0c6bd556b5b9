"""The fall latch: one fall however much the fall test flickers, ended by time upright."""

import pytest

from freegait.errors import ConfigError
from freegait.sim.fall_latch import FallLatch


def rises(down):
    return sum(1 for a, b in zip([False, *down[:-1]], down, strict=True) if b and not a)


def run(flags, dt=0.01, clear_time=0.05):
    latch = FallLatch(clear_time)
    return [latch.update(f, dt) for f in flags]


def test_flicker_within_the_clear_time_is_one_fall():
    flags = [False, True, False, True, False, False, True, False] + [False] * 6
    down = run(flags)
    assert rises(down) == 1
    # Down from the first fall test until five clear ticks after the last one.
    assert down[:1] == [False] and all(down[1:11]) and not any(down[11:])


def test_two_falls_apart_by_more_than_the_clear_time_count_twice():
    down = run([True] + [False] * 5 + [False] * 3 + [True, False])
    assert rises(down) == 2


def test_zero_clear_time_follows_the_test_and_bad_values_are_refused():
    assert run([True, False, True], clear_time=0.0) == [True, False, True]
    with pytest.raises(ConfigError):
        FallLatch(-1.0)
