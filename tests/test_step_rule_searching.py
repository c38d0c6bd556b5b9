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


def test_a_fresh_swing_holds_its_neighbours():
    assert _lifted(_legs_with_swing(retries=0)) == []


def test_a_refused_swing_or_a_restep_lets_its_neighbours_step():
    assert _lifted(_legs_with_swing(retries=1)) == [0, 4]
    assert _lifted(_legs_with_swing(retries=0, liftoff_bears=False)) == [0, 4]


def test_stability_still_decides():
    rule = FreeStepRule(ControllerConfig(), NB)
    legs = _legs_with_swing(retries=3)
    worth = np.ones(6, dtype=bool)
    # Stable on five feet only: with leg 5 in the air, no second leg may lift.
    lifted = rule.decide(0.0, legs, LAGS, worth, 0.08, lambda s: 0.05 if s.sum() >= 5 else 0.0)
    assert lifted == []
