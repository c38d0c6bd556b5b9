"""The crawl's planner: its geometry checked against brute force, a trap it plans out of,
and the quadruped walking from a stance that held the greedy crawl."""

from __future__ import annotations

import math

import numpy as np
import pytest

from freegait.controller.config import ControllerConfig
from freegait.controller.controller import CRAWL_PATIENCE_S, FreeGaitController
from freegait.controller.crawl import Crawl
from freegait.controller.crawl_plan import CrawlPlanner, farthest, lift_planes
from freegait.errors import ConfigError
from freegait.robot.builtin import builtin_robot
from quadruped_crawl import random_feet, triangle_margin, walk

QUAD = builtin_robot("quadruped")
CENTRES = QUAD.workspaces.centre[:, :2].tolist()
RADII = QUAD.workspaces.radius.tolist()
NEIGHBOURS = [(int(a), int(b)) for a, b in QUAD.neighbours]
MARGIN = 0.019
FORWARD = (1.0, 0.0)

#: Stance of the greedy crawl stuck on random stance 18: the right hind foot (leg 2) at the
#: back wall of its workspace, so the body cannot go forward, and neither it nor the right
#: front foot (leg 3) has room to lift.
PINNED = [(0.298, 0.227), (-0.196, 0.193), (-0.318, -0.197), (0.31, -0.187)]


def _in_workspaces(feet, shift, tol: float = 1e-9) -> bool:
    return all(
        math.hypot(fx - shift[0] - cx, fy - shift[1] - cy) <= r + tol
        for (fx, fy), (cx, cy), r in zip(feet, CENTRES, RADII, strict=True)
    )


@pytest.mark.parametrize("seed", range(4))
def test_farthest_beats_every_sampled_point_of_disks_and_half_planes(seed: int) -> None:
    rng = np.random.default_rng(seed)
    empty = 0
    for _ in range(40):
        disks = [(*rng.normal(0, 0.03, 2), rng.uniform(0.04, 0.08)) for _ in range(3)]
        planes = []
        for _ in range(rng.integers(0, 4)):
            a = rng.uniform(0, 2 * math.pi)
            planes.append((math.cos(a), math.sin(a), rng.normal(-0.01, 0.02)))
        a = rng.uniform(0, 2 * math.pi)
        u = (math.cos(a), math.sin(a))
        found = farthest(disks, planes, u)
        pts = rng.uniform(-0.2, 0.2, (20000, 2))
        ok = np.ones(len(pts), dtype=bool)
        for qx, qy, r in disks:
            ok &= np.hypot(pts[:, 0] - qx, pts[:, 1] - qy) <= r
        for nx, ny, h in planes:
            ok &= pts @ [nx, ny] >= h
        if found is None:
            assert not ok.any()
            empty += 1
            continue
        x, y = found
        assert all(math.hypot(x - qx, y - qy) <= r + 1e-9 for qx, qy, r in disks)
        assert all(nx * x + ny * y >= h - 1e-9 for nx, ny, h in planes)
        if ok.any():
            assert float((pts[ok] @ u).max()) <= u[0] * x + u[1] * y + 1e-12
    assert 0 < empty < 40


@pytest.mark.parametrize("leg", range(4))
def test_lift_planes_hold_exactly_where_the_lift_keeps_its_margin(leg: int) -> None:
    rng = np.random.default_rng(leg)
    com = (0.004, -0.003)
    for _ in range(20):
        feet = random_feet(rng)
        planes = lift_planes(feet, com, leg, MARGIN)
        tri = [feet[i] for i in range(4) if i != leg]
        for x, y in rng.uniform(-0.08, 0.08, (200, 2)):
            inside = all(nx * x + ny * y >= h for nx, ny, h in planes)
            margin = triangle_margin(tri, com[0] + x, com[1] + y)
            assert inside == (margin >= MARGIN) or abs(margin - MARGIN) < 1e-12


def test_reach_is_the_farthest_shift_along_the_line_that_keeps_the_feet_in() -> None:
    planner = CrawlPlanner(CENTRES, RADII, MARGIN)
    rng = np.random.default_rng(11)
    for _ in range(50):
        feet = random_feet(rng)
        a = rng.uniform(0, 2 * math.pi)
        u = (math.cos(a), math.sin(a))
        reach = planner.reach(feet, u)
        ts = np.linspace(-0.2, 0.2, 40001)
        ok = [t for t in ts if _in_workspaces(feet, (t * u[0], t * u[1]), tol=0.0)]
        assert ok, "the body's own place keeps the feet in"
        assert reach == pytest.approx(max(ok), abs=1e-5)
        assert _in_workspaces(feet, (reach * u[0], reach * u[1]))


def test_the_plan_steps_out_of_a_trap_the_greedy_crawl_is_held_in() -> None:
    com = (0.0, 0.0)
    greedy = Crawl(CENTRES, RADII, NEIGHBOURS, MARGIN)
    assert greedy.liftable(greedy.rooms(PINNED, com), None) == [True, True, False, False]
    planner = CrawlPlanner(CENTRES, RADII, MARGIN)
    now = planner.reach(PINNED, FORWARD)
    assert abs(now) < 1e-3  # the body cannot go forward
    # One step ahead, no landing of legs 0 or 1 lets the body on.
    one = CrawlPlanner(CENTRES, RADII, MARGIN, depth=1).plan(PINNED, com, FORWARD)
    assert one is not None and one.progress < now + 1e-3
    plan = planner.plan(PINNED, com, FORWARD, least_move=0.01)
    assert plan is not None
    assert plan.first.leg in (0, 1)
    assert 2 in [s.leg for s in plan.steps]  # the pinned leg steps within the plan
    assert plan.progress > now + 0.05
    # Every planned step is one the crawl can make: the body at its shift keeps every foot
    # in its workspace and the lift's margin, and the foot lands in its workspace there.
    feet = list(PINNED)
    for s in plan.steps:
        assert _in_workspaces(feet, s.body)
        tri = [feet[i] for i in range(4) if i != s.leg]
        assert triangle_margin(tri, com[0] + s.body[0], com[1] + s.body[1]) >= MARGIN - 1e-9
        (cx, cy), r = CENTRES[s.leg], RADII[s.leg]
        assert math.hypot(s.landing[0] - s.body[0] - cx, s.landing[1] - s.body[1] - cy) <= r
        assert math.hypot(s.landing[0] - feet[s.leg][0], s.landing[1] - feet[s.leg][1]) >= 0.01
        feet[s.leg] = s.landing
    assert planner.reach(feet, FORWARD) == pytest.approx(plan.progress, abs=1e-12)


def test_a_lift_now_lands_in_the_workspace_where_the_body_is() -> None:
    planner = CrawlPlanner(CENTRES, RADII, MARGIN)
    plan = planner.plan(PINNED, (0.0, 0.0), FORWARD, legs=[1], body_now=True, least_move=0.01)
    assert plan is not None
    first = plan.first
    assert (first.leg, first.body) == (1, (0.0, 0.0))
    (cx, cy), r = CENTRES[1], RADII[1]
    assert math.hypot(first.landing[0] - cx, first.landing[1] - cy) <= r


def test_no_plan_where_no_leg_can_lift() -> None:
    planner = CrawlPlanner(CENTRES, RADII, 0.2)
    assert planner.plan(QUAD.references_in_body[:, :2].tolist(), (0.0, 0.0), FORWARD) is None


def test_the_planned_crawl_walks_from_a_stance_that_holds_the_greedy_one() -> None:
    # Random stance 14: the greedy crawl's landings pin two feet at their workspaces' walls
    # within a second, and one leg then steps back and forth on its own.
    held = walk(14, crawl_plan_steps=0)
    assert held["displacement_m"] < 0.1
    m = walk(14)
    assert m["falls"] == 0
    assert m["displacement_m"] >= 0.3


def test_a_negative_plan_length_is_refused_by_name() -> None:
    with pytest.raises(ConfigError, match=r"controller.crawl_plan_steps: must be an integer >= 0"):
        ControllerConfig(crawl_plan_steps=-1)


def test_a_leg_that_holds_the_turn_too_long_gives_it_up_until_a_foot_moves() -> None:
    ctl = FreeGaitController(QUAD, ControllerConfig(stability_margin=0.015))
    room = [True, True, True, True]
    assert ctl._patience(0.0, 1, room) == room
    assert ctl._patience(CRAWL_PATIENCE_S - 0.01, 2, room) == room  # the wait is the crawl's
    assert ctl._patience(CRAWL_PATIENCE_S, 2, room) == [True, True, False, True]
    # The next holder gets a whole wait of its own.
    assert ctl._patience(CRAWL_PATIENCE_S + 0.5, 3, room) == [True, True, False, True]
    assert ctl._patience(2 * CRAWL_PATIENCE_S, 3, room) == [True, True, False, False]
    ctl._event(1, "lift")  # a foot moves: every leg may take the turn again
    assert ctl._patience(2 * CRAWL_PATIENCE_S + 0.1, 0, room) == room
    assert ctl._patience(2 * CRAWL_PATIENCE_S + 0.1, 0, [False, True, True, True]) == [
        False, True, True, True]


def test_a_holder_whose_room_closes_under_the_sway_gives_up_the_turn_at_once() -> None:
    ctl = FreeGaitController(QUAD, ControllerConfig(stability_margin=0.015))
    room = [True, True, True, True]
    assert ctl._patience(0.0, 3, room) == room
    # The body swayed toward leg 3's lift, but the legs' mass followed the feet and its room
    # closed: it gives up the turn now, not after the whole wait, and does not take it back
    # when the sway toward another leg opens its room again.
    assert ctl._patience(0.01, 3, [True, True, True, False]) == [True, True, True, False]
    assert ctl._patience(0.02, 1, room) == [True, True, True, False]
    assert ctl._patience(0.03, 1, [True, False, True, True]) == [True, False, True, False]
    ctl._event(0, "touchdown")
    assert ctl._patience(0.04, None, room) == room


def test_two_legs_whose_rooms_close_under_their_sways_do_not_pass_the_turn_back_and_forth(
) -> None:
    # Random stance 33: the planar plan promised legs 1 and 3 a lift that the sensed margin
    # never allowed, and the turn passed between them for 1 s before the patience ran out.
    m = walk(33)
    assert m["falls"] == 0
    assert m["displacement_m"] >= 0.3


@pytest.mark.parametrize("seed", [3, 4])
def test_the_body_walks_on_during_a_crawl_swing_only_while_the_landing_stays_in_reach(
    seed: int,
) -> None:
    # Random stances 3 and 4: the body walking on during a swing left its landing outside
    # the workspace's wall, and the foot stood outside its workspace once down.
    m = walk(seed)
    assert m["workspace_violations"] == 0
    assert m["displacement_m"] >= 0.3
