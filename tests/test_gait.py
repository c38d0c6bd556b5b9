import numpy as np

from freegait.controller.gait import choose_lifts, neighbour_winners

NB = np.array([[5, 1], [0, 2], [1, 3], [2, 4], [3, 5], [4, 0]])


def test_alternate_legs_win_and_ties_break_by_index():
    lags = np.array([0.05, -0.05, 0.05, -0.05, 0.05, -0.05])
    stance = np.ones(6, dtype=bool)
    assert neighbour_winners(lags, stance, NB).tolist() == [1, 0, 1, 0, 1, 0]
    equal = neighbour_winners(np.zeros(6), stance, NB)
    assert equal.tolist() == [1, 0, 0, 0, 0, 0]


def test_swinging_neighbour_blocks():
    lags = np.array([0.05, -0.05, 0.05, -0.05, 0.05, -0.05])
    stance = np.ones(6, dtype=bool)
    stance[1] = False
    win = neighbour_winners(lags, stance, NB)
    assert not win[0] and not win[2] and win[4]


def test_choose_lifts_respects_stability_and_order():
    lags = np.array([0.05, 0.0, 0.04, 0.0, 0.03, 0.0])
    candidates = np.array([1, 0, 1, 0, 1, 0], dtype=bool)
    stance = np.ones(6, dtype=bool)
    calls = []

    def margin(support):
        calls.append(support.copy())
        return 0.05 if support.sum() >= 4 else 0.0  # stable only on four legs or more

    lifted = choose_lifts(candidates, lags, stance, margin, required_margin=0.02)
    # Most lagging first; each accepted lift shrinks the support the next is checked on.
    assert lifted == [0, 2]
    assert [int(c.sum()) for c in calls] == [5, 4, 3]


def test_lags_a_settle_apart_are_a_tie_taken_in_ring_order():
    """Six legs in a ring, lags differing by hundredths of a millimetre (a physics settle):
    the legs lift as a tripod (ring positions 0, 2, 4), not as the two most-lagging
    opposite legs that would leave every other leg next to a swing."""
    from freegait.controller.gait import choose_lifts

    lags = np.array([1.1e-5, 0.0, 5e-6, 1.1e-5, 5e-6, 0.0])
    neighbours = np.array([[5, 1], [0, 2], [1, 3], [2, 4], [3, 5], [4, 0]])
    lifted = choose_lifts(np.ones(6, bool), lags, np.ones(6, bool), lambda s: 1.0, 0.0,
                          neighbours)
    assert sorted(lifted) == [0, 2, 4]
    # Lags a few millimetres apart still go most-lagging first.
    lags = np.array([0.0, 0.0, 0.0, 0.02, 0.0, 0.0])
    lifted = choose_lifts(np.ones(6, bool), lags, np.ones(6, bool), lambda s: 1.0, 0.0,
                          neighbours)
    assert lifted[0] == 3


def test_a_released_neighbour_does_not_hold_its_neighbours():
    # Leg 5 lags most but rests after an aborted search (it supports and may not lift);
    # legs 0 and 4 beside it lag next.
    lags = np.array([0.05, 0.01, -0.02, 0.01, 0.04, 0.06])
    stance = np.ones(6, dtype=bool)
    held = neighbour_winners(lags, stance, NB)
    assert not held[0] and not held[4]  # leg 5 holds them (the paper's rule)
    released = np.zeros(6, dtype=bool)
    released[5] = True
    free = neighbour_winners(lags, stance, NB, released=released) & ~released
    assert free.tolist() == [1, 0, 0, 0, 1, 0]
    # Both may lift (they are not each other's neighbours) when stability allows.
    assert choose_lifts(free, lags, stance, lambda s: 0.05, 0.02, NB) == [0, 4]
    # While leg 5 swings instead, the neighbour test keeps them down.
    swinging = stance.copy()
    swinging[5] = False
    assert choose_lifts(free, lags, swinging, lambda s: 0.05, 0.02, NB) == []
