"""Footholds seen: an optional classifier orders the search, and the simulator's truth is one."""

from __future__ import annotations

import numpy as np
import pytest

from freegait.command import DrivingCommand
from freegait.controller import ControllerConfig, FreeGaitController, Observation, Sensors
from freegait.controller.footholds import FootholdSearch
from freegait.controller.odometry import Odometry
from freegait.controller.perception import accepted_first
from freegait.errors import ConfigError
from freegait.robot import builtin_robot
from freegait.run import run_episode
from freegait.scenario import load_scenario
from freegait.sim.kinematic import KinematicSimulator
from freegait.sim.seen_footholds import GroundTruthFootholds
from freegait.terrain import make_terrain

ROBOT = builtin_robot("hexapod")
CFG = ControllerConfig()


def _search() -> FootholdSearch:
    ws = ROBOT.workspaces
    top = ws.centre[:, 2] + ws.z_above
    return FootholdSearch(CFG, ROBOT.references_in_body, ws, top, Odometry())


def _behind(limit_x: float):
    """A classifier that accepts only points with x below ``limit_x`` [m] (body frame)."""
    return lambda points: np.asarray(points)[:, 0] < limit_x


def test_accepted_points_go_first_each_group_in_its_order() -> None:
    points = np.array([[0.3, 0, 0], [0.1, 1, 0], [0.4, 2, 0], [0.0, 3, 0]], dtype=float)
    out = accepted_first(points, _behind(0.2))
    assert out[:, 1].tolist() == [1.0, 3.0, 0.0, 2.0]
    assert accepted_first(points, None) is points
    assert accepted_first(points, _behind(1.0)) is points  # all accepted: nothing to move
    assert accepted_first(points, _behind(-1.0)) is points  # none accepted: the blind order


def test_the_search_tries_seen_footholds_first_and_keeps_the_rest() -> None:
    search = _search()
    refs = ROBOT.references_in_body
    aep = refs[0] + np.array([0.03, 0.0, 0.0])
    blind = search.start_swing(0, refs[0], aep).candidates
    search.classifier = _behind(refs[0, 0])
    seen = search.start_swing(0, refs[0], aep).candidates
    # The same candidates, the accepted ones (behind the reference) first.
    assert sorted(map(tuple, seen.tolist())) == sorted(map(tuple, blind.tolist()))
    accepted = seen[:, 0] < refs[0, 0]
    first_rejected = int(np.argmin(accepted))
    assert accepted[:first_rejected].all() and not accepted[first_rejected:].any()
    assert np.allclose(seen[:first_rejected], blind[blind[:, 0] < refs[0, 0]])
    # The AEP itself is rejected, so the step rule's best foothold is an accepted one.
    best = search.best_foothold(0, aep)
    assert best is not None and best[0] < refs[0, 0]
    assert np.allclose(best, seen[0])


def test_a_carried_target_that_becomes_rejected_gives_way() -> None:
    ctl = FreeGaitController(ROBOT, ControllerConfig(speed=0.2))
    feet = ROBOT.references_in_body.copy()
    ctl.reset(Sensors(0.0, feet, np.ones(6, bool), 0.0, 0.0))
    verdict = {"limit": np.inf}
    ctl.use_foothold_classifier(lambda p: np.asarray(p)[:, 0] < verdict["limit"])
    go = DrivingCommand()
    ctl.step(Observation(Sensors(0.01, feet, np.ones(6, bool), 0.0, 0.0), go))
    swings = ctl._legs.swings
    assert swings, "the first tick lifts a tripod"
    leg, swing = next(iter(swings.items()))
    target = swing.target.copy()
    # Perception now rejects everything at or ahead of the target's x: next tick it moves.
    verdict["limit"] = float(target[0]) - 1e-3
    stance = np.array([p == "support" for p in ctl.stats.phases])
    ctl.step(Observation(Sensors(0.02, feet, stance, 0.0, 0.0), go))
    assert ctl._legs.swings[leg].target[0] < verdict["limit"]
    ctl.use_foothold_classifier(None)
    assert ctl._footholds.classifier is None


def test_ground_truth_footholds_judge_the_true_ground_clear_of_edges() -> None:
    terrain = make_terrain("forbidden_cells", cell=0.05, density=0.3, seed=4)
    sim = KinematicSimulator(ROBOT, terrain)
    sim.reset(ROBOT.references_in_body)
    pose = sim.body_to_world()
    rng = np.random.default_rng(0)
    points = np.c_[rng.uniform(-0.6, 0.6, (400, 2)), np.full(400, -0.1)]
    world = points @ pose[:3, :3].T + pose[:3, 3]
    margin = 0.012
    seen = GroundTruthFootholds(sim, terrain, margin)(points)
    # Independently: solid under the point and everywhere on a fine circle of the margin.
    angles = np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False)
    fine = np.ones(len(points), bool)
    for r in (0.0, margin):
        for a in angles:
            fine &= terrain.solid(world[:, 0] + r * np.cos(a), world[:, 1] + r * np.sin(a))
    assert not (seen & ~terrain.solid(world[:, 0], world[:, 1])).any()
    assert (seen | ~fine).all()  # every point clear on the fine circle is accepted
    assert 0 < seen.sum() < len(points)
    exact = GroundTruthFootholds(sim, terrain, 0.0)(points)
    assert np.array_equal(exact, terrain.solid(world[:, 0], world[:, 1]))


@pytest.mark.parametrize("margin", [-0.01, float("nan"), "1"])
def test_a_bad_edge_margin_names_the_field(margin: object) -> None:
    terrain = make_terrain("flat")
    sim = KinematicSimulator(ROBOT, terrain)
    with pytest.raises(ConfigError, match="edge_margin: must be a number >= 0 m"):
        GroundTruthFootholds(sim, terrain, margin)  # type: ignore[arg-type]


def test_an_episode_with_footholds_seen_probes_fewer_holes() -> None:
    text = """
duration = 4.0
sim = "kinematic"
[terrain]
kind = "forbidden_cells"
cell = 0.05
density = 0.3
seed = 3
[[commands]]
t = 0.0
radius = inf
"""
    handed: list[object] = []

    def see(episode) -> None:
        handed.append(episode)
        episode.controller.use_foothold_classifier(
            GroundTruthFootholds(episode.sim, episode.terrain, 0.0)
        )

    blind = run_episode(load_scenario(text), progress=False).metrics
    seen = run_episode(load_scenario(text), progress=False, setup=see).metrics
    assert len(handed) == 1
    assert blind["foothold_retries"] > 0
    assert seen["foothold_retries"] < blind["foothold_retries"]
    assert seen["displacement_m"] > 0.3


def test_seeing_lends_the_ground_truth_or_nothing() -> None:
    from freegait.episode import EpisodeStepper
    from freegait.sim.seen_footholds import seeing

    assert seeing(None) is None
    episode = EpisodeStepper(load_scenario(
        'duration = 1.0\nsim = "kinematic"\n[[commands]]\nt = 0.0\nradius = inf\n'
    ))
    setup = seeing(0.01)
    assert setup is not None
    setup(episode)
    classifier = episode.controller._footholds.classifier
    assert isinstance(classifier, GroundTruthFootholds)
    # Flat ground bears everywhere: every point is accepted.
    assert classifier(np.zeros((3, 3))).all()
