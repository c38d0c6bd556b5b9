"""The rules that keep a physical robot walking, each in a constructed situation.

Swing budget, refused-spot memory, catch refractory time and budget, deadlock by progress,
re-step priority over a failing swing, contact hysteresis, gyro odometry.
"""

from __future__ import annotations

import numpy as np

from freegait.command import DrivingCommand
from freegait.controller import ControllerConfig, FreeGaitController, Observation, Sensors
from freegait.controller.controller import gravity_in_body
from freegait.controller.deadlock import DeadlockMonitor, Recovery
from freegait.controller.footholds import FootholdSearch
from freegait.controller.legs import Legs
from freegait.controller.odometry import Odometry
from freegait.controller.reflexes import CatchReflex, LostFootholdReflex
from freegait.controller.sensing import ContactFilter
from freegait.controller.step_rule import lags_and_distances
from freegait.controller.swing import SwingPhase, climb_z
from freegait.geometry import rot_z
from freegait.robot import builtin_robot

ROBOT = builtin_robot("hexapod")
CFG = ControllerConfig()


def _search(odometry: Odometry | None = None) -> FootholdSearch:
    ws = ROBOT.workspaces
    top = ws.centre[:, 2] + ws.z_above
    return FootholdSearch(CFG, ROBOT.references_in_body, ws, top, odometry or Odometry())


def _swing(search: FootholdSearch, leg: int = 0):
    refs = ROBOT.references_in_body
    return search.start_swing(leg, refs[leg], refs[leg] + np.array([0.02, 0.0, 0.0]))


def _refuse_targets(search: FootholdSearch, swing, count: int) -> None:
    """The foot goes down on its target ``count`` times and is refused each time."""
    for _ in range(count):
        swing.foot[:2] = swing.target[:2]
        search.refuse(0, swing, swing.foot)


def test_a_refused_spot_is_never_tried_again_within_the_clearance() -> None:
    search = _search()
    swing = _swing(search)
    for _ in range(5):
        swing.foot[:2] = swing.target[:2]  # the foot went down on its target and was refused
        search.refuse(0, swing, swing.foot)
        refused = np.array(swing.refused_xy)
        left = swing.candidates[:, :2]
        dx = left[:, None, 0] - refused[None, :, 0]
        dy = left[:, None, 1] - refused[None, :, 1]
        gaps = np.hypot(dx, dy)
        assert np.all(gaps > CFG.hole_clearance)
    assert search.retries == 5 and len(swing.refused_xy) == 5


def test_refused_spots_stay_on_the_ground_while_the_body_moves() -> None:
    odometry = Odometry()
    search = _search(odometry)
    swing = _swing(search)
    swing.foot[:2] = swing.target[:2]
    spot_in_body = swing.foot[:2].copy()
    search.refuse(0, swing, swing.foot)
    # The body advances 5 cm and turns 0.1 rad: the spot, fixed on the ground, moves in the
    # body frame by the inverse motion.
    feet_transform = np.eye(4)
    feet_transform[:3, :3] = rot_z(-0.1)
    feet_transform[:3, 3] = rot_z(-0.1) @ np.array([-0.05, 0.0, 0.0])
    odometry.move(feet_transform)
    expected = (feet_transform[:3, :3] @ np.append(spot_in_body, 0.0) + feet_transform[:3, 3])[:2]
    back = odometry.odometry_to_body_xy(np.array(swing.refused_xy))[0]
    np.testing.assert_allclose(back, expected, atol=1e-12)


def test_a_swing_over_its_refusal_budget_goes_back_to_its_liftoff_point() -> None:
    search = _search()
    swing = _swing(search)
    _refuse_targets(search, swing, CFG.swing_budget_refusals)
    assert swing.aborting and search.aborts == 1
    assert len(swing.candidates) == 0
    np.testing.assert_array_equal(swing.target, swing.liftoff)


def test_a_swing_over_its_time_budget_is_aborted_by_the_controller() -> None:
    ctl = FreeGaitController(ROBOT)
    feet = ROBOT.references_in_body.copy()
    ctl.reset(Sensors(0.0, feet, np.ones(6, bool), 0.0, 0.0))
    go = DrivingCommand()
    t, aborted_at = 0.0, None
    for _ in range(600):
        t += 0.01
        stance = np.array([p == "support" for p in ctl.stats.phases])
        # The ground never answers a swinging foot: no contact except where it stands.
        action = ctl.step(Observation(Sensors(t, feet, stance, 0.0, 0.0), go))
        feet = action.feet_in_body
        if ctl.stats.aborts and aborted_at is None:
            aborted_at = t
    assert aborted_at is not None
    # Refusals come every ~0.4 s, so the refusal budget or the time budget ends the swing
    # well before the time budget doubles.
    assert aborted_at <= 2 * CFG.swing_budget_time


def test_catch_reflex_rests_after_firing_and_has_a_budget_per_swing() -> None:
    cfg = ControllerConfig(catch_time=0.01, catch_refractory_time=0.5, catch_budget=2)
    reflex = CatchReflex(cfg)
    legs = Legs(ROBOT.references_in_body.copy())
    search = _search()
    legs.swings[0] = _swing(search)
    legs.stance[0] = False
    legs.sensed = legs.stance.copy()
    legs.sensed[1:3] = False  # two feet lost their contact: the sensed support is 3 feet
    com = np.array([0.0, 0.0, 0.0])
    gravity = np.array([0.0, 0.0, -1.0])
    fired = []
    pitch = 0.0
    for k in range(150):
        t = 0.01 * k
        pitch += 0.03  # 3 rad/s: tipping
        lowered = reflex.update(t, 0.01, np.array([0.0, pitch]), np.zeros(2), legs, com, gravity)
        for leg in lowered:
            search.catch_target(leg, legs.swings[leg])
            fired.append(t)
        legs.swings[0].phase = SwingPhase.TRANSFER  # the swing tries to go on
    # Lowered twice (the budget), the second time only after the refractory time.
    assert len(fired) == 2
    assert fired[1] - fired[0] >= cfg.catch_refractory_time - 1e-9


def test_catch_reflex_lowers_onto_a_spot_not_refused() -> None:
    search = _search()
    swing = _swing(search)
    swing.foot[:2] = swing.target[:2]
    search.refuse(0, swing, swing.foot)  # refused here; the foot is right above the spot
    search.catch_target(0, swing)
    refused = np.array(swing.refused_xy[0])
    assert swing.phase is SwingPhase.LOWER
    assert np.hypot(*(swing.target[:2] - refused)) > CFG.hole_clearance


def test_deadlock_by_progress_escalates_and_resets_on_progress() -> None:
    cfg = ControllerConfig(progress_window=1.0, progress_threshold=0.01)
    monitor = DeadlockMonitor(cfg, ROBOT.characteristic_length)
    odometry = Odometry()
    found = []
    for k in range(400):
        t = 0.01 * k
        recovery = monitor.judge_progress(
            t, moving=True, new_command=k == 0, steps=0, odometry=odometry
        )
        if recovery is not None:
            found.append((round(t, 2), recovery))
    assert [r for _, r in found[:3]] == [
        Recovery.ABORT_SWINGS, Recovery.RESTEP_LOST, Recovery.ESCAPE
    ]
    assert found[0][0] >= cfg.progress_window - 1e-9
    # Progress resets the escalation: after moving, the first recovery is again an abort.
    step = np.eye(4)
    step[0, 3] = -0.05
    odometry.move(step)
    for k in range(400, 600):
        t = 0.01 * k
        recovery = monitor.judge_progress(t, moving=True, new_command=False, steps=0,
                                          odometry=odometry)
        if recovery is not None:
            assert recovery is Recovery.ABORT_SWINGS
            break
    else:
        raise AssertionError("no deadlock after progress stopped again")


def test_no_deadlock_while_steps_complete_and_the_body_progresses() -> None:
    cfg = ControllerConfig(progress_window=1.0)
    monitor = DeadlockMonitor(cfg, ROBOT.characteristic_length)
    odometry = Odometry()
    step = np.eye(4)
    step[0, 3] = -0.003  # 0.3 m/s
    for k in range(300):
        odometry.move(step)
        assert monitor.judge_progress(0.01 * k, moving=True, new_command=k == 0,
                                      steps=k // 40, odometry=odometry) is None


def test_a_lost_foothold_outranks_a_neighbours_failing_swing() -> None:
    reflex = LostFootholdReflex(CFG, ROBOT.neighbours, np.full(ROBOT.n_legs, -1.0))
    legs = Legs(ROBOT.references_in_body.copy())
    search = _search()
    leg, neighbour = 1, int(ROBOT.neighbours[1][0])
    legs.swings[neighbour] = _swing(search, neighbour)
    legs.stance[neighbour] = False
    legs.swings[neighbour].age = 3 * CFG.swing_time  # a failing swing
    contact = legs.stance.copy()
    contact[leg] = False  # leg 1 stands but senses nothing: its foothold is lost
    aborted: list[int] = []
    lifted: list[int] = []
    for k in range(40):
        reflex.update(0.01 * k, 0.01, legs, contact, lifted.append, aborted.append)
    assert aborted and aborted[0] == neighbour
    assert not lifted  # the neighbour is still in the air: the lost leg waits for it
    # Once the neighbour has landed, the lost leg re-steps.
    del legs.swings[neighbour]
    legs.stance[neighbour] = True
    reflex.update(0.5, 0.01, legs, contact, lifted.append, aborted.append)
    assert lifted == [leg]


def test_contact_hysteresis_ignores_short_dropouts_but_not_long_ones() -> None:
    contact = ContactFilter(1, off_time=0.03)
    on, off = np.array([True]), np.array([False])
    assert contact.update(0.00, on)[0]
    assert contact.update(0.01, off)[0]  # a bounce: still in contact
    assert contact.update(0.02, off)[0]
    assert not contact.update(0.04, off)[0]  # off for longer than off_time: lost
    assert contact.update(0.05, on)[0]  # made again at once


def test_gyro_odometry_sees_yaw_the_feet_did_not_command() -> None:
    commanded = np.eye(4)
    commanded[0, 3] = -0.01  # straight ahead 1 cm
    plain, gyro = Odometry(), Odometry()
    for _ in range(100):
        plain.move(commanded)
        gyro.move(commanded, measured_yaw=0.002)  # the body slips round at 0.2 rad/s
    assert abs(plain.yaw) < 1e-12
    assert abs(gyro.yaw - 0.2) < 1e-9
    # The path (straight from the start pose) is now off by the yaw: the heading error the
    # path return corrects.
    _, heading_error = gyro.path_deviation(np.array([1.0, 0.0, 0.0]))
    assert abs(heading_error - 0.2) < 1e-9


def test_path_return_turns_the_body_back_to_the_paths_heading() -> None:
    from freegait.controller.body import BodyMotion
    from freegait.controller.plan import CommandPlan

    odometry = Odometry()
    odometry.move(np.eye(4), measured_yaw=0.2)  # slipped 0.2 rad to the left
    plan = CommandPlan.build(
        DrivingCommand(), ROBOT.references_in_body, ROBOT.workspaces,
        ROBOT.characteristic_length, CFG.speed, CFG.stroke_fraction,
    )
    body = BodyMotion(CFG, ROBOT.references_in_body, ROBOT.workspaces,
                      ROBOT.characteristic_length)
    shift, yaw = body._path_return(0.01, odometry, plan)
    # The feet turn left (positive) so that the body turns right, at the bounded rate.
    assert yaw > 0.0
    assert abs(yaw) <= 0.5 * CFG.yaw_rate * 0.01 + 1e-15
    np.testing.assert_allclose(shift, 0.0, atol=1e-12)


def test_an_unfelt_supporting_foot_is_pressed_down_by_at_most_press_depth() -> None:
    reflex = LostFootholdReflex(CFG, ROBOT.neighbours, np.full(ROBOT.n_legs, -1.0))
    legs = Legs(ROBOT.references_in_body.copy())
    start = legs.feet.copy()
    contact = np.ones(ROBOT.n_legs, dtype=bool)
    contact[2] = False
    dt = 0.01
    steps = round(0.5 * CFG.contact_loss_time / dt)
    for k in range(steps):  # half the loss time: half the press depth
        reflex.update(k * dt, dt, legs, contact, lambda leg: None, lambda leg: None)
    np.testing.assert_allclose(start[2, 2] - legs.feet[2, 2], 0.5 * CFG.press_depth, atol=1e-12)
    others = np.arange(ROBOT.n_legs) != 2
    np.testing.assert_array_equal(legs.feet[others], start[others])  # felt feet stay
    for k in range(steps, 10 * steps):  # long after: never deeper than press_depth
        reflex.update(k * dt, dt, legs, contact, lambda leg: None, lambda leg: None)
    np.testing.assert_allclose(start[2, 2] - legs.feet[2, 2], CFG.press_depth, atol=1e-12)


def test_a_lost_foothold_is_not_re_stepped_when_the_body_would_tip() -> None:
    reflex = LostFootholdReflex(CFG, ROBOT.neighbours, np.full(ROBOT.n_legs, -1.0))
    legs = Legs(ROBOT.references_in_body.copy())
    contact = np.ones(ROBOT.n_legs, dtype=bool)
    contact[0] = False
    lifted: list[int] = []
    for k in range(60):
        reflex.update(0.01 * k, 0.01, legs, contact, lifted.append, lambda leg: None,
                      stable_without=lambda leg: False)
    assert not lifted
    reflex.update(0.6, 0.01, legs, contact, lifted.append, lambda leg: None,
                  stable_without=lambda leg: True)
    assert lifted == [0]


def test_holes_felt_by_one_leg_are_avoided_by_the_next_swing() -> None:
    search = _search()
    first = _swing(search)
    first.foot[:2] = first.target[:2]
    hole = first.foot[:2].copy()
    search.refuse(0, first, first.foot)
    later = _swing(search)  # a new swing toward the same ground
    gaps = np.hypot(*(later.candidates[:, :2] - hole).T)
    assert np.all(gaps > CFG.hole_clearance)
    forgetful = FootholdSearch(
        ControllerConfig(hole_memory=0), ROBOT.references_in_body, ROBOT.workspaces,
        ROBOT.workspaces.centre[:, 2] + ROBOT.workspaces.z_above, Odometry(),
    )
    swing = _swing(forgetful)
    swing.foot[:2] = swing.target[:2]
    forgetful.refuse(0, swing, swing.foot)
    np.testing.assert_allclose(_swing(forgetful).target[:2], hole, atol=1e-12)


def test_a_refused_spot_is_where_the_foot_was_felt_not_where_it_was_sent() -> None:
    search = _search()
    swing = _swing(search)
    sent = swing.target.copy()
    held_back = sent + np.array([-0.03, 0.0, 0.0])  # a hole's wall stopped it short
    search.refuse(0, swing, held_back)
    np.testing.assert_allclose(swing.refused_xy[0], held_back[:2], atol=1e-12)
    # The solid spot it was sent to is still a candidate.
    assert np.min(np.hypot(*(swing.candidates[:, :2] - sent[:2]).T)) < 1e-12


def test_a_foot_in_a_hole_stays_put_on_the_ground_while_the_body_moves() -> None:
    search = _search()
    swing = _swing(search)
    swing.set_phase(SwingPhase.LOWER)
    swing.foot[2] = swing.liftoff[2] - 0.05  # deep below the ground it left
    before = swing.foot.copy()
    step = np.eye(4)
    step[0, 3] = -0.01  # the body advanced 1 cm: ground points move back in the body frame
    swing.move_with_body(step)
    np.testing.assert_allclose(swing.foot[:2], before[:2] + np.array([-0.01, 0.0]), atol=1e-12)
    # Above the ground, a lowering foot is a body-frame target and does not move.
    swing.foot[:] = before
    swing.foot[2] = swing.liftoff[2] + 0.02
    kept = swing.foot.copy()
    swing.move_with_body(step)
    np.testing.assert_array_equal(swing.foot, kept)


def test_the_unloading_sway_heads_for_the_feet_trusted_to_bear() -> None:
    from freegait.controller.body import BodyMotion
    from freegait.controller.plan import CommandPlan

    refs = ROBOT.references_in_body
    body = BodyMotion(CFG, refs, ROBOT.workspaces, ROBOT.characteristic_length)
    stop = DrivingCommand.stop()
    plan = CommandPlan.build(stop, refs, ROBOT.workspaces, ROBOT.characteristic_length,
                             CFG.speed, CFG.stroke_fraction)
    legs = Legs(refs.copy())
    com = np.zeros(3)
    lifting, unfelt = 0, 1
    dt = 0.01
    every = body._unload_shift(lifting, legs, plan, com, dt)
    legs.bearing[unfelt] = False  # its sensor is off: the lift is judged without it
    judged = body._unload_shift(lifting, legs, plan, com, dt)

    def feet_shift_to(support: np.ndarray) -> np.ndarray:
        offset = refs[support].mean(axis=0)[:2] - com[:2]
        step = min(float(np.hypot(*offset)), CFG.speed * dt)
        return -offset * step / float(np.hypot(*offset))

    all_but_lifting = np.arange(ROBOT.n_legs) != lifting
    np.testing.assert_allclose(every[:2], feet_shift_to(all_but_lifting), atol=1e-12)
    trusted = all_but_lifting & (np.arange(ROBOT.n_legs) != unfelt)
    np.testing.assert_allclose(judged[:2], feet_shift_to(trusted), atol=1e-12)
    assert not np.allclose(every, judged)


def test_climb_height_clears_the_neighbours_footholds_along_gravity() -> None:
    rng = np.random.default_rng(3)
    for _ in range(50):
        roll, pitch = rng.uniform(-0.4, 0.4, 2)
        up = -gravity_in_body(roll, pitch)
        ground = rng.uniform(-0.15, -0.05, (2, 3))
        points = rng.uniform(-0.3, 0.3, (2, 2))
        z = climb_z(points, ground, up, CFG.step_height)
        need = float(np.max(ground @ up)) + CFG.step_height
        heights = [float(np.append(p, z) @ up) for p in points]
        # Every point clears the highest foothold by the step height; the binding one exactly.
        assert min(heights) >= need - 1e-12
        assert np.isclose(min(heights), need)
    level = climb_z(np.zeros((1, 2)), np.array([[0.1, 0.0, -0.1]]), np.array([0, 0, 1.0]), 0.03)
    assert np.isclose(level, -0.07)
    assert climb_z(np.zeros((1, 2)), np.empty((0, 3)), np.array([0, 0, 1.0]), 0.03) == -np.inf


def test_a_restep_is_never_sent_back_to_the_foothold_it_lost() -> None:
    search = _search()
    swing = _swing(search)
    search.forget_foothold(0, swing)
    assert not swing.liftoff_bears
    for _ in range(3 * CFG.swing_budget_refusals):
        swing.foot[:2] = swing.target[:2]
        search.refuse(0, swing, swing.foot)
        assert not swing.aborting and len(swing.candidates)
        # Never the lost spot, never a refused one.
        assert np.hypot(*(swing.target[:2] - swing.liftoff[:2])) > CFG.hole_clearance
    assert search.aborts == 0
    assert not search.abort(0, swing)


def test_a_refused_liftoff_point_renews_the_search_once() -> None:
    search = _search()
    swing = _swing(search)
    _refuse_targets(search, swing, CFG.swing_budget_refusals)
    assert swing.aborting and search.aborts == 1
    swing.foot[:2] = swing.liftoff[:2]  # back at the lift-off point: refused too
    search.refuse(0, swing, swing.foot)
    assert not swing.aborting and not swing.liftoff_bears and swing.retries == 0
    _refuse_targets(search, swing, 2 * CFG.swing_budget_refusals)
    # Nothing to go back to: it searched on, with no second abort and no renewed budget.
    assert search.aborts == 1 and not swing.aborting
    assert swing.retries == 2 * CFG.swing_budget_refusals


def test_the_best_foothold_skips_a_felt_hole_at_the_aep() -> None:
    search = _search()
    refs = ROBOT.references_in_body
    aep = refs[0] + np.array([0.03, 0.0, 0.0])
    assert search.best_foothold(0, aep) is None  # nothing felt: the AEP itself
    search.felt_holes.append((float(aep[0]), float(aep[1])))  # odometry at the origin
    best = search.best_foothold(0, aep)
    assert best is not None
    assert np.hypot(*(best[:2] - aep[:2])) > CFG.hole_clearance


def test_the_best_foothold_is_the_first_candidate_of_the_full_search() -> None:
    # best_foothold takes a shortcut when the AEP is clear of every felt hole and keeps the
    # felt holes in the body frame between poses; both must give exactly the ring search's
    # first candidate, before and after the body moves and the holes change.
    odometry = Odometry()
    search = _search(odometry)
    refs = ROBOT.references_in_body
    rng = np.random.default_rng(3)
    shortcut = searched = 0
    for trial in range(300):
        if trial % 10 == 0:
            odometry.move(_planar_step(rng.uniform(-0.02, 0.02, 3)))
        if trial % 3 == 0:
            leg0 = int(rng.integers(6))
            spot = refs[leg0, :2] + rng.uniform(-0.06, 0.06, 2)
            search.felt_holes.append(tuple(odometry.body_to_odometry_xy(spot[None, :])[0]))
        leg = int(rng.integers(6))
        aep = refs[leg] + np.append(rng.uniform(-0.06, 0.06, 2), 0.0)
        best = search.best_foothold(leg, aep)
        known = search._candidates(leg, aep, list(search.felt_holes))
        full = known if len(known) else search._candidates(leg, aep, [])
        assert best is not None
        assert np.array_equal(best, full[0])
        if np.array_equal(best, aep):
            shortcut += 1
        else:
            searched += 1
    assert shortcut > 50 and searched > 50  # both ways were taken


def _planar_step(motion: np.ndarray) -> np.ndarray:
    """A 4x4 feet transform for a planar body step (dx, dy, dyaw) [m, m, rad]."""
    c, s = np.cos(motion[2]), np.sin(motion[2])
    step = np.eye(4)
    step[:2, :2] = ((c, -s), (s, c))
    step[:2, 3] = motion[:2]
    return step


def test_a_leg_standing_on_its_best_foothold_does_not_step_in_place() -> None:
    # The first leg's AEP is a felt hole, and the leg stands on the foothold next to it that
    # a swing would choose; its neighbours lead it, so the step rule gives it the turn. It
    # must not lift to land on the same spot again.
    ctl = FreeGaitController(ROBOT)
    feet = ROBOT.references_in_body.copy()
    ctl.reset(Sensors(0.0, feet, np.ones(6, bool), 0.0, 0.0))
    ctl.step(Observation(Sensors(0.0, feet, np.ones(6, bool), 0.0, 0.0), DrivingCommand()))
    plan = ctl._plan
    search = ctl._footholds
    search.felt_holes.append(tuple(ctl._odometry.body_to_odometry_xy(plan.aep[None, 0, :2])[0]))
    best = search.best_foothold(0, plan.aep[0])
    legs = ctl._legs
    legs.swings.clear()  # all feet down again (the first tick lifted a tripod)
    for mask in (legs.stance, legs.sensed, legs.bearing):
        mask[:] = True
    legs.feet[:] = ctl._refs
    legs.feet[0, :2] = best[:2]
    for k in ROBOT.neighbours[0]:
        legs.feet[k, 0] += 0.03  # the neighbours lead
    lags, distance = lags_and_distances(legs, ctl._refs, plan)
    assert distance[0] >= CFG.min_step  # by the AEP alone, a step would be worth it
    assert lags[0] > lags[ROBOT.neighbours[0]].max()
    lifted: list[int] = []
    ctl._lift = lifted.append  # type: ignore[method-assign]
    ctl._decide_lifts(0.01, plan, np.array([0.0, 0.0, -1.0]), ctl._com())
    assert 0 not in lifted


def test_a_supporting_foot_that_does_not_bear_does_not_freeze_the_body() -> None:
    from freegait.controller.body import BodyMotion

    refs = ROBOT.references_in_body
    body = BodyMotion(CFG, refs, ROBOT.workspaces, ROBOT.characteristic_length)
    ws = ROBOT.workspaces
    legs = Legs(refs.copy())
    in_hole = 2
    legs.feet[in_hole, 2] = ws.centre[in_hole, 2] - ws.z_below[in_hole]  # pressed to the floor
    down = np.eye(4)
    down[2, 3] = -1e-3  # the feet go 1 mm down in the body frame: the body rises
    gravity, com = np.array([0.0, 0.0, -1.0]), np.zeros(3)

    def feasible() -> bool:
        tick = body._tick(legs, legs.feet[legs.bearing], gravity, com)
        return body._feasible(down, tick)

    assert not feasible()  # a bearing foot at its floor holds the body where it is
    legs.bearing[in_hole] = False  # its sensor is off and five others sense
    assert feasible()
    legs.feet[in_hole, 0] = ws.centre[in_hole, 0] + ws.radius[in_hole]  # at its wall
    down[0, 3] = 1e-3  # and the step carries it through the wall: the wall still holds
    assert not feasible()


def test_while_a_swing_searches_the_body_keeps_the_stability_margin() -> None:
    # Five feet support and the sixth swings. A body step that leaves a static margin
    # between min_margin and stability_margin is taken while the swing is a plain one, and
    # refused once the ground has refused it (a search can last seconds).
    from freegait.controller.body import BodyMotion
    from freegait.stability import static_margin

    refs = ROBOT.references_in_body
    body = BodyMotion(CFG, refs, ROBOT.workspaces, ROBOT.characteristic_length)
    legs = Legs(refs.copy())
    search = _search()
    legs.swings[0] = _swing(search)
    for mask in (legs.stance, legs.sensed, legs.bearing):
        mask[0] = False
    gravity = np.array([0.0, 0.0, -1.0])
    support = legs.feet[legs.stance]
    toward = refs[0, :2] / np.hypot(*refs[0, :2])  # toward the lifted foot
    # The centre of mass 3 cm inside the support's edge on that side, and a body step of
    # 1.5 cm toward it (the feet move the other way).
    offsets = np.linspace(0.0, 0.2, 4001)
    inside = [static_margin(np.append(o * toward, 0.0), support, gravity) for o in offsets]
    com = np.append(offsets[np.argmin(np.abs(np.array(inside) - 0.03))] * toward, 0.0)
    step = np.eye(4)
    step[:2, 3] = -0.015 * toward
    margin = static_margin(com, support, gravity)
    after = static_margin(com, support + step[:3, 3], gravity)
    assert margin > CFG.stability_margin > after > CFG.min_margin

    def feasible() -> bool:
        return body._feasible(step, body._tick(legs, legs.feet[legs.bearing], gravity, com))

    assert feasible()
    search.refuse(0, legs.swings[0], legs.swings[0].target)
    assert legs.swings[0].retries == 1
    assert not feasible()


def test_a_foot_that_does_not_bear_is_held_inside_its_workspace_as_the_body_moves() -> None:
    controller = FreeGaitController(ROBOT, CFG)
    legs = controller._legs
    ws = ROBOT.workspaces
    floor = controller._limits.bottom_z
    legs.feet[2, 2] = floor[2]
    legs.feet[4, 2] = floor[4]
    legs.bearing[2] = False
    down = np.eye(4)
    down[2, 3] = -5e-3
    controller._move_body(down, None, 0.01)
    assert legs.feet[2, 2] == floor[2]  # held at its floor, sliding along z
    assert legs.feet[4, 2] == floor[4] - 5e-3  # a bearing foot moves rigidly with the body
    assert np.all(legs.feet[[0, 1, 3, 5], 2] == ROBOT.references_in_body[[0, 1, 3, 5], 2] - 5e-3)
    assert ws.centre[2, 2] - ws.z_below[2] < floor[2]


def test_a_tipping_robot_presses_its_unfelt_feet_down_to_the_workspace_floor() -> None:
    floor = np.full(ROBOT.n_legs, -0.2)
    reflex = LostFootholdReflex(CFG, ROBOT.neighbours, floor)
    legs = Legs(ROBOT.references_in_body.copy())
    contact = np.zeros(ROBOT.n_legs, dtype=bool)
    contact[[0, 3]] = True  # two feet sense the ground: the robot has tipped onto them
    dt = 0.01
    for k in range(200):
        reflex.update(k * dt, dt, legs, contact, lambda leg: None, lambda leg: None)
    hanging = [1, 2, 4, 5]
    np.testing.assert_allclose(legs.feet[hanging, 2], floor[hanging], atol=1e-12)
    assert np.all(legs.feet[[0, 3], 2] == ROBOT.references_in_body[[0, 3], 2])


def test_with_fewer_than_three_felt_feet_the_lost_ones_are_not_trusted_to_bear() -> None:
    reflex = LostFootholdReflex(CFG, ROBOT.neighbours, np.full(ROBOT.n_legs, -1.0))
    legs = Legs(ROBOT.references_in_body.copy())
    contact = np.ones(ROBOT.n_legs, dtype=bool)
    contact[2] = False  # in a hole from the start
    dt = 0.01
    never = lambda leg: False  # noqa: E731
    steps = round(2 * CFG.contact_loss_time / dt)
    for k in range(steps):
        reflex.update(k * dt, dt, legs, contact, lambda leg: None, lambda leg: None, never)
    contact[[3, 4, 5]] = False  # three more sensors go off just now
    reflex.update(steps * dt, dt, legs, contact, lambda leg: None, lambda leg: None, never)
    assert legs.sensed.tolist() == [True, True, False, False, False, False]
    # Two felt feet cannot hold the robot: trust the supports, but not the lost foot.
    assert legs.bearing.tolist() == [True, True, False, True, True, True]
    contact[[3, 4, 5]] = True
    reflex.update((steps + 1) * dt, dt, legs, contact, lambda leg: None, lambda leg: None, never)
    assert legs.bearing.tolist() == legs.sensed.tolist()


def _return_gaps(rest: float) -> list[float]:
    """Times [s] from each return of an aborted swing to that leg's next lift, on ground
    with hardly any foothold (forbidden cells at density 0.9)."""
    from freegait.run import run_episode
    from freegait.scenario import scenario_from_dict

    data = {
        "duration": 8.0, "sim": "kinematic", "seed": 3,
        "terrain": {"kind": "forbidden_cells", "cell": 0.05, "density": 0.9},
        "controller": {"return_rest_time": rest},
        "commands": [{"t": 0.0, "crab": 0.0}],
    }
    events = run_episode(scenario_from_dict(data), progress=False).log.events
    gaps = []
    for back in events[events["kind"] == "return"]:
        later = events[
            (events["leg"] == back["leg"]) & (events["kind"] == "lift")
            & (events["time"] >= back["time"])
        ]
        if len(later):
            gaps.append(float(later[0]["time"] - back["time"]))
    return gaps


def test_a_leg_back_from_an_aborted_search_rests_before_it_lifts_again() -> None:
    # Without the rest, the leg lifts again in the tick it lands, toward the same holes.
    assert min(_return_gaps(0.0)) < 0.05
    gaps = _return_gaps(1.0)
    assert gaps and min(gaps) >= 1.0 - 0.011


def _felt_foothold_search(memory: int) -> tuple[FootholdSearch, np.ndarray]:
    """A search that remembers one foothold 4 cm beside leg 0's intended AEP, on ground
    fixed while the body has since moved 3 cm forward."""
    odometry = Odometry()
    search = FootholdSearch(
        ControllerConfig(hole_memory=memory), ROBOT.references_in_body, ROBOT.workspaces,
        ROBOT.workspaces.centre[:, 2] + ROBOT.workspaces.z_above, odometry,
    )
    refs = ROBOT.references_in_body
    aep = refs[0] + np.array([0.02, 0.0, 0.0])
    stood = aep + np.array([0.03, 0.04, 0.0])  # in the body frame before the move
    search.remember_foothold(stood)
    forward = np.eye(4)
    forward[0, 3] = -0.03  # the feet move back by 3 cm in the body frame
    odometry.move(forward)
    return search, stood + np.array([-0.03, 0.0, 0.0])


def test_a_refused_swing_tries_a_felt_foothold_near_its_aep_first() -> None:
    search, known = _felt_foothold_search(memory=32)
    swing = _swing(search)
    # The first try is the AEP itself, as in the paper; the known foothold comes next.
    np.testing.assert_allclose(swing.target[:2], swing.intended[:2], atol=1e-12)
    swing.foot[:2] = swing.target[:2]
    search.refuse(0, swing, swing.foot)
    np.testing.assert_allclose(swing.target[:2], known[:2], atol=1e-12)
    # Without the memory the next try is the nearest ring point instead.
    forgetful, _ = _felt_foothold_search(memory=0)
    other = _swing(forgetful)
    other.foot[:2] = other.target[:2]
    forgetful.refuse(0, other, other.foot)
    assert np.hypot(*(other.target[:2] - known[:2])) > 0.01


def test_a_felt_foothold_near_a_felt_hole_is_not_offered() -> None:
    search, known = _felt_foothold_search(memory=32)
    swing = _swing(search)
    swing.foot[:2] = known[:2] + np.array([0.005, 0.0])  # a hole 5 mm from it
    search.refuse(0, swing, swing.foot)
    gaps = np.hypot(*(swing.candidates[:, :2] - known[:2]).T)
    assert np.all(gaps > CFG.hole_clearance)
