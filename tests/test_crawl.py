"""The four-legged crawl: the room a sway has, checked against brute force, and its rules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from freegait.controller.config import ControllerConfig
from freegait.controller.crawl import (
    FOOTHOLD_EXTRA_M,
    KEEP_EXTRA_M,
    TAKE_EXTRA_M,
    Crawl,
    SwayRoom,
    farthest_point,
    shift_disks,
    sway_room,
)
from freegait.controller.legs import Legs
from freegait.controller.step_rule import FreeStepRule
from freegait.robot.builtin import builtin_robot
from freegait.scenario import scenario_from_dict
from quadruped_crawl import random_feet, triangle_margin, walk

QUAD = builtin_robot("quadruped")
CENTRES = QUAD.workspaces.centre[:, :2].tolist()
RADII = QUAD.workspaces.radius.tolist()
NEIGHBOURS = [(int(a), int(b)) for a, b in QUAD.neighbours]
MARGIN = 0.02


def _inside(disks, x: float, y: float, tol: float = 1e-9) -> bool:
    return all(math.hypot(x - qx, y - qy) <= r + tol for qx, qy, r in disks)


def _edge_margin(a, b, away_from, x: float, y: float) -> float:
    """Signed distance of (x, y) from the line a-b, positive away from ``away_from``."""
    ex, ey = b[0] - a[0], b[1] - a[1]
    n = (-ey / math.hypot(ex, ey), ex / math.hypot(ex, ey))
    if n[0] * (away_from[0] - a[0]) + n[1] * (away_from[1] - a[1]) > 0:
        n = (-n[0], -n[1])
    return n[0] * (x - a[0]) + n[1] * (y - a[1])


@pytest.mark.parametrize("seed", range(5))
def test_farthest_point_beats_every_sampled_point_of_the_intersection(seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(40):
        disks = [(*rng.normal(0, 0.03, 2), rng.uniform(0.03, 0.08)) for _ in range(4)]
        angle = rng.uniform(0, 2 * math.pi)
        nx, ny = math.cos(angle), math.sin(angle)
        found = farthest_point(disks, nx, ny)
        pts = rng.uniform(-0.2, 0.2, (20000, 2))
        ok = np.ones(len(pts), dtype=bool)
        for qx, qy, r in disks:
            ok &= np.hypot(pts[:, 0] - qx, pts[:, 1] - qy) <= r
        if found is None:
            assert not ok.any()
            continue
        assert _inside(disks, *found)
        if ok.any():
            assert float((pts[ok] @ [nx, ny]).max()) <= nx * found[0] + ny * found[1] + 1e-12


def test_disks_that_do_not_meet_have_no_farthest_point() -> None:
    assert farthest_point([(0.0, 0.0, 0.05), (0.2, 0.0, 0.05)], 1.0, 0.0) is None


@pytest.mark.parametrize("seed", range(5))
def test_sway_room_is_the_best_sway_and_keeps_the_feet_in_their_workspaces(seed: int) -> None:
    rng = np.random.default_rng(seed)
    com = (0.0, 0.0)
    for _ in range(30):
        feet = random_feet(rng)
        disks = shift_disks(feet, CENTRES, RADII)
        for leg in range(4):
            room = sway_room(feet, disks, com, leg, NEIGHBOURS[leg])
            tri = [feet[i] for i in range(4) if i != leg]
            assert room.margin_now == pytest.approx(triangle_margin(tri, *com), abs=1e-12)
            sx, sy = room.shift_best
            # The feet moved by the opposite shift stay inside their workspaces...
            for (fx, fy), (cx, cy), r in zip(feet, CENTRES, RADII, strict=True):
                assert math.hypot(fx - sx - cx, fy - sy - cy) <= r + 1e-9
            assert room.margin_best == pytest.approx(
                triangle_margin(tri, com[0] + sx, com[1] + sy), abs=1e-12
            )
            # ...and no sampled shift moves the centre of mass farther across the diagonal.
            a, b = feet[NEIGHBOURS[leg][0]], feet[NEIGHBOURS[leg][1]]
            best = _edge_margin(a, b, feet[leg], com[0] + sx, com[1] + sy)
            shifts = rng.uniform(-0.15, 0.15, (5000, 2))
            for x, y in shifts:
                if _inside(disks, x, y):
                    assert _edge_margin(a, b, feet[leg], com[0] + x, com[1] + y) <= best + 1e-12


def test_the_best_sway_does_not_change_when_the_body_moves_inside_its_workspaces() -> None:
    rng = np.random.default_rng(7)
    for _ in range(50):
        feet = random_feet(rng, share=0.6)
        t = rng.normal(0, 0.01, 2)
        moved = [(x - t[0], y - t[1]) for x, y in feet]
        for leg in range(4):
            here = sway_room(feet, shift_disks(feet, CENTRES, RADII), (0.0, 0.0), leg,
                             NEIGHBOURS[leg])
            there = sway_room(moved, shift_disks(moved, CENTRES, RADII), (0.0, 0.0), leg,
                              NEIGHBOURS[leg])
            assert there.margin_best == pytest.approx(here.margin_best, abs=1e-12)


def test_the_sway_stops_at_the_margin_it_needs() -> None:
    rng = np.random.default_rng(3)
    crawl = Crawl(CENTRES, RADII, NEIGHBOURS, MARGIN)
    checked = 0
    for _ in range(200):
        feet = random_feet(rng)
        for leg, room in enumerate(crawl.rooms(feet, (0.0, 0.0))):
            target = room.shift_for(MARGIN + KEEP_EXTRA_M)
            if room.margin_best < MARGIN + KEEP_EXTRA_M:
                assert target is None
                assert crawl.sway(room, 1.0) == (0.0, 0.0)
                continue
            tri = [feet[i] for i in range(4) if i != leg]
            assert triangle_margin(tri, *target) >= MARGIN + KEEP_EXTRA_M - 1e-12
            if room.margin_now < MARGIN + KEEP_EXTRA_M:
                assert triangle_margin(tri, *target) == pytest.approx(
                    MARGIN + KEEP_EXTRA_M, abs=1e-3)
                step = crawl.sway(room, 0.004)
                # The feet move against the body, by the step limit at most.
                assert math.hypot(*step) <= 0.004 + 1e-12
                assert step[0] * target[0] + step[1] * target[1] < 0
                checked += 1
    assert checked > 20


def test_a_turn_is_taken_with_more_room_than_it_is_kept_with() -> None:
    crawl = Crawl(CENTRES, RADII, NEIGHBOURS, MARGIN)
    between = (MARGIN + KEEP_EXTRA_M + MARGIN + TAKE_EXTRA_M) / 2
    rooms = [SwayRoom(0.0, m, (0.0, 0.0)) for m in (between, between, MARGIN, 0.05)]
    assert crawl.liftable(rooms, holder=0) == [True, False, False, True]
    assert crawl.liftable(rooms, holder=None) == [False, False, False, True]
    assert crawl.liftable(rooms, holder=2) == [False, False, False, True]


def test_the_landing_foothold_leaves_the_next_leg_room_when_one_does() -> None:
    crawl = Crawl(CENTRES, RADII, NEIGHBOURS, MARGIN)
    rng = np.random.default_rng(5)
    need = MARGIN + TAKE_EXTRA_M + FOOTHOLD_EXTRA_M
    tried = 0
    for _ in range(60):
        feet = random_feet(rng)
        leg, next_leg = 0, 2
        (cx, cy), r = CENTRES[leg], RADII[leg]
        cands = [(cx + d * math.cos(a), cy + d * math.sin(a))
                 for d in (0.0, 0.3 * r, 0.6 * r, 0.9 * r) for a in np.linspace(0, 6, 12)]
        cands.insert(0, feet[leg])  # a step in place, nearest first
        order = crawl.foothold_order(leg, cands, feet, (0.0, 0.0), next_leg, False, 0.01)
        assert sorted(order) == list(range(len(cands)))
        moves = [math.hypot(c[0] - feet[leg][0], c[1] - feet[leg][1]) >= 0.01 for c in cands]
        # Steps in place come after every step that moves the foot.
        assert all(moves[i] for i in order[: sum(moves)])

        def room(c, feet=feet, leg=leg, next_leg=next_leg):
            moved = list(feet)
            moved[leg] = c
            return sway_room(moved, shift_disks(moved, CENTRES, RADII), (0.0, 0.0), next_leg,
                             NEIGHBOURS[next_leg]).margin_best

        good = [i for i in range(len(cands)) if moves[i] and room(cands[i]) >= need]
        if good:
            tried += 1
            assert order[0] == good[0]
    assert tried > 5


def _legs(feet_xy) -> Legs:
    return Legs(np.array([[x, y, -0.1] for x, y in feet_xy]))


def test_a_stuck_leg_hands_its_turn_to_a_neighbour_that_has_room() -> None:
    rule = FreeStepRule(ControllerConfig(), QUAD.neighbours)
    legs = _legs(QUAD.references_in_body[:, :2].tolist())
    lags = np.array([0.01, 0.02, 0.05, 0.0])  # leg 2 is due
    worth = np.array([False, False, True, False])  # only leg 2 is worth a step
    never = lambda support: -1.0  # noqa: E731 (no lift is stable yet: the turn is held)
    # Leg 2 has no room; its neighbours 1 and 3 have.
    got = rule.decide_crawl(0.0, legs, lags, worth, never, [True, True, False, True])
    assert got == []
    assert rule.stuck == 2
    assert rule.unloading == 1  # the more lagging of its neighbours with room
    # With room, the most lagging leg worth stepping takes the turn.
    rule.reset()
    worth = np.array([False, True, True, False])
    got = rule.decide_crawl(0.0, legs, lags, worth, never, [True, True, True, True])
    assert (got, rule.unloading, rule.stuck) == ([], 2, None)
    # The holder keeps its turn while it has room, even when another lags more.
    got = rule.decide_crawl(0.0, legs, np.array([0.0, 0.09, 0.05, 0.0]), worth, never,
                            [True, True, True, True])
    assert rule.unloading == 2
    # Once the support left is stable, the holder lifts.
    got = rule.decide_crawl(0.0, legs, lags, worth, lambda support: 1.0,
                            [True, True, True, True])
    assert got == [2] and rule.unloading is None


def test_the_quadruped_crawls_away_from_a_stance_that_held_it() -> None:
    # Random stance 0 held the quadruped at 1.3 cm for 6 s: its due leg stood at the edge
    # of its workspace with no sway toward the other feet's centroid left.
    m = walk(0)
    assert m["falls"] == 0
    assert m["displacement_m"] >= 0.3
    assert m["steps"] >= 12


def test_the_quadruped_lifts_at_its_own_margin_where_two_centimetres_hold_it() -> None:
    # Random stance 2: every lift the greedy crawl could make room for needed less than the
    # 2 cm (plus the turn's extra) the other robots lift at; at the quadruped's 1.5 cm it
    # walks. (The planned crawl walks from it at 2 cm too.)
    held = walk(2, stability_margin=0.02, crawl_plan_steps=0)
    assert held["displacement_m"] < 0.1
    m = walk(2, crawl_plan_steps=0)
    assert m["falls"] == 0
    assert m["displacement_m"] >= 0.3


def test_the_quadruped_walks_with_its_own_settings_unless_told() -> None:
    d = {"robot": {"model": "quadruped"}, "commands": [{"t": 0.0, "radius": float("inf")}]}
    own = scenario_from_dict(d).controller
    assert (own.swing_time, own.stability_margin) == (0.25, 0.015)
    d["controller"] = {"swing_time": 0.4}
    told = scenario_from_dict(d).controller
    assert (told.swing_time, told.stability_margin) == (0.4, 0.015)
    d["controller"] = {"stability_margin": 0.02}
    assert scenario_from_dict(d).controller.stability_margin == 0.02
    d = {"robot": {"model": "hexapod"}, "commands": [{"t": 0.0, "radius": float("inf")}]}
    plain = scenario_from_dict(d).controller
    assert plain.swing_time == ControllerConfig().swing_time
    assert plain.stability_margin == ControllerConfig().stability_margin
