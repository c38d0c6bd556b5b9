"""The controller's reactions to feet that lose their footing, on synthetic sensor streams."""

import numpy as np

from freegait.command import DrivingCommand
from freegait.controller import ControllerConfig, FreeGaitController, Observation, Sensors
from freegait.robot import hexapod

ROBOT = hexapod()


def sensors(t, feet, contact, roll=0.0, pitch=0.0):
    return Sensors(time=t, feet_in_body=feet, contact=np.asarray(contact, bool), roll=roll,
                   pitch=pitch)


def test_a_foothold_lost_for_good_is_stepped_again():
    ctl = FreeGaitController(ROBOT, ControllerConfig(contact_loss_time=0.3))
    feet = ROBOT.references_in_body.copy()
    ctl.reset(sensors(0.0, feet, [True] * 6))
    stop = DrivingCommand.stop()  # no step of its own: only the lost foothold moves a leg
    contact = np.ones(6, bool)
    contact[2] = False  # L3's touch sensor goes quiet
    phases = []
    for k in range(1, 40):
        action = ctl.step(Observation(sensors(0.01 * k, feet, contact), stop))
        feet = action.feet_in_body
        phases.append(ctl.stats.phases[2])
    # Not before 0.3 s (a short dropout is ignored), then L3 swings and it is counted.
    assert all(p == "support" for p in phases[:28])
    assert phases[-1] != "support"
    assert ctl.stats.retries == 1
    assert all(p == "support" for i, p in enumerate(ctl.stats.phases) if i != 2)


def test_short_contact_dropouts_are_ignored():
    ctl = FreeGaitController(ROBOT)
    feet = ROBOT.references_in_body.copy()
    ctl.reset(sensors(0.0, feet, [True] * 6))
    stop = DrivingCommand.stop()
    for k in range(1, 100):
        contact = np.ones(6, bool)
        contact[k % 6] = k % 7 != 0  # a foot drops out for one tick now and then
        ctl.step(Observation(sensors(0.01 * k, feet, contact), stop))
    assert ctl.stats.retries == 0
    assert set(ctl.stats.phases) == {"support"}


def test_catch_reflex_lowers_swinging_feet_when_the_body_tips():
    ctl = FreeGaitController(ROBOT)
    feet = ROBOT.references_in_body.copy()
    ctl.reset(sensors(0.0, feet, [True] * 6))
    go = DrivingCommand()
    t = 0.0
    # Walk until a tripod is in the air, well into its swing.
    for _ in range(200):
        t += 0.01
        action = ctl.step(Observation(sensors(t, feet, action_contact(ctl)), go))
        feet = action.feet_in_body
        if sum(p == "transfer" for p in ctl.stats.phases) == 3:
            break
    swinging = [i for i, p in enumerate(ctl.stats.phases) if p != "support"]
    assert len(swinging) == 3
    # Now two of the three supporting feet lose contact and the body pitches quickly.
    contact = np.ones(6, bool)
    contact[swinging] = False
    supporting = [i for i in range(6) if i not in swinging]
    contact[supporting[:2]] = False
    pitch = 0.0
    for _ in range(8):  # the contact filter needs contact_off_time to believe the loss
        t += 0.01
        pitch += 0.02  # 2 rad/s, far beyond what the posture balance commands
        feet = ctl.step(Observation(sensors(t, feet, contact, pitch=pitch), go)).feet_in_body
    assert ctl.stats.catches >= 1
    assert all(ctl.stats.phases[i] == "lower" for i in swinging)
    # The caught feet go down onto the candidate footholds nearest to them: their targets
    # move horizontally by less than the search pattern's spacing.
    before = feet[swinging, :2].copy()
    t += 0.01
    action = ctl.step(Observation(sensors(t, feet, contact, pitch=pitch), go))
    spacing = ctl.config.search_radius / ctl.config.search_rings
    moved = np.hypot(*(action.feet_in_body[swinging, :2] - before).T)
    assert np.all(moved <= spacing)


def action_contact(ctl):
    """Contact as a simulator would report it: the supporting feet touch the ground."""
    return np.array([p == "support" for p in ctl.stats.phases])


def test_a_lost_foothold_waiting_for_the_margin_sways_the_body_over_the_felt_feet():
    # Only legs 0, 1 and 3 sense the ground, and the line from foot 0 to foot 3 passes
    # through the centre of mass: their margin is about zero. Legs 2, 4 and 5 lose their
    # footholds; the first (2) may re-step only once the felt feet hold the body with
    # min_margin, so the body sways over them until they do.
    from freegait.stability import static_margin

    cfg = ControllerConfig()
    ctl = FreeGaitController(ROBOT, cfg)
    feet = ROBOT.references_in_body.copy()
    ctl.reset(sensors(0.0, feet, [True] * 6))
    stop = DrivingCommand.stop()
    felt = np.array([True, True, False, True, False, False])
    down = np.array([0.0, 0.0, -1.0])
    margins, phases = [], []
    for k in range(1, 200):
        com = ctl._com()  # the controller's own centre of mass, in the body frame
        margins.append(static_margin(com, feet[felt], down))
        contact = felt & action_contact(ctl)
        action = ctl.step(Observation(sensors(0.01 * k, feet, contact), stop))
        feet = action.feet_in_body
        phases.append(ctl.stats.phases)
        if ctl.stats.resteps:
            break
    assert margins[0] < cfg.min_margin / 2
    # Leg 2 re-stepped (and leg 4 with it: with 2 lifted its support still holds), and
    # the felt feet stand.
    assert phases[-1][2] != "support"
    assert all(phases[-1][i] == "support" for i in np.flatnonzero(felt))
    # The sway raised the felt feet's margin to min_margin when the re-step came (pressing
    # the unfelt feet down moves the centre of mass by a fraction of a millimetre first).
    assert min(margins) > -1e-3
    assert margins[-1] >= cfg.min_margin - 1e-3


def test_a_re_step_climbs_straight_up_before_it_moves_on():
    """A foot that lost its foothold (slid into a hole) is lifted straight up to its climb
    height, and only then carried toward its new foothold (clear of the spot it lost): moved
    sideways while still in the hole, it would be pressed against the hole's wall and held
    there by friction."""
    ctl = FreeGaitController(ROBOT, ControllerConfig(contact_loss_time=0.3))
    feet = ROBOT.references_in_body.copy()
    ctl.reset(sensors(0.0, feet, [True] * 6))
    stop = DrivingCommand.stop()
    contact = np.ones(6, bool)
    contact[2] = False
    trace = []
    for k in range(1, 80):
        action = ctl.step(Observation(sensors(0.01 * k, feet, contact), stop))
        feet = action.feet_in_body
        trace.append((ctl.stats.phases[2], feet[2].copy()))
    phases = [phase for phase, _ in trace]
    first = phases.index("lift")
    end = next(i for i in range(first, len(phases)) if phases[i] != "lift")
    lifting = [foot for _, foot in trace[first:end]]
    assert len(lifting) >= 5
    start = lifting[0]
    # Straight up while lifting: the height grows, the horizontal position does not change.
    assert all(np.allclose(foot[:2], start[:2], atol=1e-12) for foot in lifting)
    assert lifting[-1][2] > start[2] + 0.02
    # Then it moves on, clear of the lost spot.
    after = [foot for phase, foot in trace[end:] if phase in ("transfer", "lower")]
    assert after and np.hypot(*(after[-1][:2] - start[:2])) > ControllerConfig().hole_clearance
