"""A supporting foot that slides into a hole with its sensor on has lost its foothold.

Constructed situations for :class:`~freegait.controller.reflexes.LostFootholdReflex`'s
sinking test: the body turns about the line through two planted feet, as when a third foot
slides down a hole's wall, while the controller holds every foot where it was in the body
frame; the IMU's gravity is all that changes.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from freegait.controller import ControllerConfig
from freegait.controller.legs import Legs
from freegait.controller.reflexes import LostFootholdReflex
from freegait.robot import builtin_robot

ROBOT = builtin_robot("hexapod")
CFG = ControllerConfig()
DT = 0.01
DOWN = np.array([0.0, 0.0, -1.0])
SINKING_LEG = 0  # L1; its ring neighbours are L2 (1) and R1 (5)
AXIS_LEGS = (1, 5)


def _pivot(angle: float) -> Rotation:
    """The body's rotation when it has turned by ``angle`` [rad] about the line through the
    feet of ``AXIS_LEGS`` (which stay put on the ground)."""
    a, b = ROBOT.references_in_body[list(AXIS_LEGS)]
    axis = (b - a) / np.linalg.norm(b - a)
    return Rotation.from_rotvec(angle * axis)


def _run(
    angles: np.ndarray, contact: np.ndarray, *, sink_depth: float = CFG.sink_depth
) -> tuple[LostFootholdReflex, list[int], list[bool]]:
    """Tick the reflex over the body turning through ``angles`` with the feet held in the
    body frame; returns the reflex, the legs it re-stepped (the feet that rose off the
    ground, their sensors off, are re-stepped too once ``contact_loss_time`` has passed)
    and whether the sinking leg was judged sinking at each tick."""
    config = ControllerConfig(sink_depth=sink_depth)
    reflex = LostFootholdReflex(config, ROBOT.neighbours, np.full(ROBOT.n_legs, -1.0))
    legs = Legs(ROBOT.references_in_body.copy())
    lifted: list[int] = []
    judged: list[bool] = []
    for k, angle in enumerate(angles):
        gravity = _pivot(float(angle)).inv().apply(DOWN)  # world down seen in the body
        reflex.update(k * DT, DT, legs, contact, lifted.append, lambda leg: None,
                      gravity=gravity)
        judged.append(bool(reflex.sinking[SINKING_LEG]))
        if SINKING_LEG in lifted:
            break
    return reflex, lifted, judged


def _drop(angle: float) -> float:
    """How far [m] the sinking leg's foot went down when the body turned by ``angle``."""
    foot = ROBOT.references_in_body[SINKING_LEG]
    a = ROBOT.references_in_body[AXIS_LEGS[0]]
    return float(foot[2] - (a + _pivot(angle).apply(foot - a))[2])


def _toward_the_sinking_foot(angle: float) -> float:
    """``angle`` signed so that the turn lowers the sinking leg's foot."""
    return angle if _drop(1e-3) > 0.0 else -angle


def test_a_foot_sliding_down_with_its_sensor_on_is_re_stepped_at_once() -> None:
    # L1's foot goes down 1 mm a tick along the hole's wall; its sensor and those of the two
    # feet on the axis stay on, the others lift off the ground as the body turns.
    contact = np.zeros(ROBOT.n_legs, dtype=bool)
    contact[[SINKING_LEG, *AXIS_LEGS]] = True
    step = _toward_the_sinking_foot(1.0)
    angles = np.linspace(0.0, 0.3, 301) * step
    _, lifted, judged = _run(angles, contact)
    assert lifted[-1] == SINKING_LEG
    first = judged.index(True)
    # Judged once it had gone down by sink_depth (to within a tick's drop), not before.
    assert _drop(angles[first - 1]) <= CFG.sink_depth + 1e-9 < _drop(angles[first]) + 2e-3
    assert _drop(angles[first]) > CFG.sink_depth - 1e-9


def test_a_foot_that_rises_is_not_sinking() -> None:
    contact = np.zeros(ROBOT.n_legs, dtype=bool)
    contact[[SINKING_LEG, *AXIS_LEGS]] = True
    angles = -np.linspace(0.0, 0.3, 301) * _toward_the_sinking_foot(1.0)
    reflex, lifted, judged = _run(angles, contact)
    assert SINKING_LEG not in lifted and not any(judged)
    assert not reflex.sinking[[SINKING_LEG, *AXIS_LEGS]].any()
    # The feet on the other side, their sensors off, went down as the body turned toward
    # them: no ground holds them, so they have lost their footholds too.
    assert reflex.sinking[[2, 3, 4]].all()


def test_feet_that_stand_while_the_body_turns_are_not_sinking() -> None:
    # The body turns and shifts, and the controller moves every supporting foot by the
    # inverse in the body frame (feet fixed on the ground): no foot's height changes
    # against the others, whatever the body does.
    reflex = LostFootholdReflex(CFG, ROBOT.neighbours, np.full(ROBOT.n_legs, -1.0))
    world = ROBOT.references_in_body.copy()
    legs = Legs(world.copy())
    contact = np.ones(ROBOT.n_legs, dtype=bool)
    rng = np.random.default_rng(5)
    lifted: list[int] = []
    for k in range(400):
        attitude = Rotation.from_euler("xyz", rng.uniform(-0.3, 0.3, 3))
        position = rng.uniform(-0.05, 0.05, 3)
        legs.feet[:] = attitude.inv().apply(world - position)
        reflex.update(k * DT, DT, legs, contact, lifted.append, lambda leg: None,
                      gravity=attitude.inv().apply(DOWN))
        assert not reflex.sinking.any()
    assert not lifted


def test_without_sink_depth_a_sliding_foot_is_not_judged() -> None:
    contact = np.zeros(ROBOT.n_legs, dtype=bool)
    contact[[SINKING_LEG, *AXIS_LEGS]] = True
    angles = np.linspace(0.0, 0.3, 301) * _toward_the_sinking_foot(1.0)
    _, lifted, judged = _run(angles, contact, sink_depth=0.0)
    assert SINKING_LEG not in lifted and not any(judged)


def test_a_foot_pressed_down_by_the_reflex_is_not_sinking() -> None:
    # L1's sensor is off: the reflex presses it down by press_depth (which equals the
    # default sink_depth). The press is the controller's own motion, not sinking.
    reflex = LostFootholdReflex(CFG, ROBOT.neighbours, np.full(ROBOT.n_legs, -1.0))
    legs = Legs(ROBOT.references_in_body.copy())
    contact = np.ones(ROBOT.n_legs, dtype=bool)
    contact[SINKING_LEG] = False
    start = legs.feet[SINKING_LEG, 2]
    ticks = round(CFG.contact_loss_time / DT) - 1
    for k in range(ticks):
        reflex.update(k * DT, DT, legs, contact, lambda leg: None, lambda leg: None,
                      gravity=DOWN)
        assert not reflex.sinking[SINKING_LEG]
    assert start - legs.feet[SINKING_LEG, 2] > 0.9 * CFG.press_depth
