"""The step rule beside a leg that searches among holes (docs/controller.md, "When to step")."""

import numpy as np

from freegait.controller.config import ControllerConfig
from freegait.controller.legs import Legs
from freegait.controller.step_rule import FreeStepRule
from freegait.controller.swing import Swing

NB = np.array([[5, 1], [0, 2], [1, 3], [2, 4], [3, 5], [4, 0]])
LAGS = np.array([0.05, 0.01, -0.02, 0.01, 0.04, 0.0])


def _legs_with_swing(retries: int, liftoff_bears: bool = True) -> Legs:
    legs = Legs(np.zeros((6, 3)))
    point = np.zeros(3)
    legs.swings[5] = Swing(
        foot=point.copy(), liftoff=point.copy(), intended=point.copy(),
        candidates=np.zeros((0, 3)), apex_z=0.0, retries=retries, liftoff_bears=liftoff_bears,
    )
    legs.stance[5] = False
    return legs


def _lifted(legs: Legs) -> list[int]:
    rule = FreeStepRule(ControllerConfig(), NB)
    worth = np.ones(6, dtype=bool)
    return rule.decide(0.0, legs, LAGS, worth, stroke=0.08, margin_of=lambda s: 0.05)


def test_a_swing_holds_its_neighbours_whether_it_searches_or_not():
    # Legs 0 and 4 beside the swinging leg 5 lag most; the paper's rule keeps them down
    # while it is in the air: a fresh swing, one the ground refused, and a re-step alike.
    assert _lifted(_legs_with_swing(retries=0)) == []
    assert _lifted(_legs_with_swing(retries=1)) == []
    assert _lifted(_legs_with_swing(retries=0, liftoff_bears=False)) == []


def test_stability_still_decides():
    rule = FreeStepRule(ControllerConfig(), NB)
    legs = _legs_with_swing(retries=3)
    worth = np.ones(6, dtype=bool)
    # Stable on five feet only: with leg 5 in the air, no second leg may lift.
    lifted = rule.decide(0.0, legs, LAGS, worth, 0.08, lambda s: 0.05 if s.sum() >= 5 else 0.0)
    assert lifted == []


# Leg 0 lags most: it wins over both neighbours (5 and 1) and holds them.
REST_LAGS = np.array([0.06, 0.05, -0.02, 0.01, 0.0, 0.05])


def _decide(rule: FreeStepRule, t: float) -> list[int]:
    legs = Legs(np.zeros((6, 3)))
    worth = np.ones(6, dtype=bool)
    return rule.decide(t, legs, REST_LAGS, worth, stroke=0.08, margin_of=lambda s: 0.05)


def test_a_leg_back_from_an_aborted_search_rests_and_frees_its_neighbours():
    cfg = ControllerConfig(return_rest_time=1.0)
    assert 0 in _decide(FreeStepRule(cfg, NB), 10.0)
    rule = FreeStepRule(cfg, NB)
    rule.rest(0, 10.0)
    resting = _decide(rule, 10.5)
    assert 0 not in resting
    # Its neighbours 1 and 5 lag more than their other neighbours: both may go now.
    assert set(resting) >= {1, 5}
    # After the rest it takes its turn again.
    assert 0 in _decide(rule, 11.01)


def test_no_rest_when_the_rest_time_is_zero():
    rule = FreeStepRule(ControllerConfig(return_rest_time=0.0), NB)
    rule.rest(0, 10.0)
    assert 0 in _decide(rule, 10.0)
