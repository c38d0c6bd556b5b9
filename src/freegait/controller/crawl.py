"""The room a four-legged crawl has to sway in: how stable a lift can be made by moving the body.

On four legs every lift needs the body swayed over the other three feet, and the sway moves
every supporting foot the other way in the body frame. :func:`sway_room` finds, for one leg,
the body shift that most raises the static margin of the support left when it lifts while
keeping every supporting foot in its workspace cylinder, and the margin reached there.

That best margin does not change when the body translates inside its workspaces: only where
the feet stand decides it. So the crawl chooses each landing foothold for the room it leaves
the lifts that follow (:meth:`Crawl.foothold_order`), sways toward the best shift before a lift, and
passes the turn to a leg that has room when the one whose turn it is has none
(docs/controller.md, "Four legs").

Planar and in the body frame; the centre of mass is fixed in the body frame, so moving the
body by ``d`` moves every foot by ``-d``: the margin of the centre of mass over the feet
moved is the margin of ``com + d`` over the feet where they are.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

#: Slack [m] in the disk-membership tests.
INSIDE_TOL_M = 1e-12

Point = tuple[float, float]
Disk = tuple[float, float, float]


@dataclass(frozen=True)
class SwayRoom:
    """The best sway for one lift.

    Attributes:
        margin_now: margin [m] of the support left by the lift, body where it is.
        margin_best: the largest margin [m] a body shift can give it (``-inf``: no shift
            keeps every foot inside its workspace).
        shift_best: (x, y) body shift [m] that gives ``margin_best``.
    """

    margin_now: float
    margin_best: float
    shift_best: Point

    def shift_for(self, margin: float) -> Point | None:
        """The shift along the way to the best one whose margin reaches ``margin`` [m], or
        ``None`` if no shift reaches it. The margin is concave along the way (a minimum of
        linear functions), so the point found has at least ``margin``."""
        if self.margin_best < margin:
            return None
        if self.margin_now >= margin:
            return (0.0, 0.0)
        share = (margin - self.margin_now) / (self.margin_best - self.margin_now)
        return (share * self.shift_best[0], share * self.shift_best[1])


def triangle_edges(tri: Sequence[Point]) -> list[tuple[float, float, float]]:
    """Inward unit normals and offsets ``(nx, ny, c)`` of a triangle's edges: the margin of a
    point ``p`` over an edge is ``n . p - c``."""
    (ax, ay), (bx, by), (cx, cy) = tri
    orient = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
    sign = 1.0 if orient > 0.0 else -1.0
    out = []
    for (px, py), (qx, qy) in (((ax, ay), (bx, by)), ((bx, by), (cx, cy)), ((cx, cy), (ax, ay))):
        ex, ey = qx - px, qy - py
        length = math.hypot(ex, ey)
        if length < 1e-12:
            continue
        nx, ny = -sign * ey / length, sign * ex / length
        out.append((nx, ny, nx * px + ny * py))
    return out


def _margin(edges: list[tuple[float, float, float]], x: float, y: float) -> float:
    return min(nx * x + ny * y - c for nx, ny, c in edges) if edges else -math.inf


def _inside(disks: Sequence[Disk], x: float, y: float) -> bool:
    return all(math.hypot(x - qx, y - qy) <= r + INSIDE_TOL_M for qx, qy, r in disks)


def circle_crossings(disks: Sequence[Disk]) -> list[Point]:
    """Every point where two of the disks' circles cross."""
    out: list[Point] = []
    for i, (ax, ay, ra) in enumerate(disks):
        for bx, by, rb in disks[i + 1:]:
            dx, dy = bx - ax, by - ay
            dist = math.hypot(dx, dy)
            if dist < 1e-12 or dist > ra + rb or dist < abs(ra - rb):
                continue
            along = (ra * ra - rb * rb + dist * dist) / (2.0 * dist)
            half = math.sqrt(max(ra * ra - along * along, 0.0))
            mx, my = ax + along * dx / dist, ay + along * dy / dist
            ux, uy = -dy / dist, dx / dist
            out += [(mx + half * ux, my + half * uy), (mx - half * ux, my - half * uy)]
    return out


def farthest_point(disks: Sequence[Disk], nx: float, ny: float) -> Point | None:
    """The point of the disks' intersection farthest along the unit ``(nx, ny)``, or ``None``
    if they do not intersect: a disk's own extreme point, or a crossing of two circles."""
    best: Point | None = None
    best_value = -math.inf
    candidates = [(qx + r * nx, qy + r * ny) for qx, qy, r in disks] + circle_crossings(disks)
    for x, y in candidates:
        value = nx * x + ny * y
        if value > best_value and _inside(disks, x, y):
            best, best_value = (x, y), value
    return best


def sway_room(
    feet_xy: Sequence[Point],
    disks_of: Sequence[Disk],
    com_xy: Point,
    leg: int,
    diagonal: tuple[int, int],
) -> SwayRoom:
    """The best sway for lifting ``leg`` of four supporting feet.

    Args:
        feet_xy: the four supporting feet [m], body frame.
        disks_of: each foot's workspace as a set of body shifts ``(x, y, radius)`` [m]: the
            foot minus its workspace's axis, and the radius (:func:`shift_disks`).
        com_xy: the centre of mass [m], body frame.
        leg: the index (into ``feet_xy``) of the leg to lift.
        diagonal: the indices of its two ring neighbours: the edge between them is the one
            the lift exposes, and the sway moves the centre of mass away from it.
    """
    tri = [feet_xy[i] for i in range(len(feet_xy)) if i != leg]
    edges = triangle_edges(tri)
    cx, cy = com_xy
    now = _margin(edges, cx, cy)
    (ax, ay), (bx, by) = feet_xy[diagonal[0]], feet_xy[diagonal[1]]
    ex, ey = bx - ax, by - ay
    length = math.hypot(ex, ey)
    if length < 1e-12:
        return SwayRoom(now, now, (0.0, 0.0))
    nx, ny = -ey / length, ex / length
    # Away from the lifted foot's side of the diagonal.
    lx, ly = feet_xy[leg]
    if nx * (lx - ax) + ny * (ly - ay) > 0.0:
        nx, ny = -nx, -ny
    best = farthest_point(disks_of, nx, ny)
    if best is None:
        return SwayRoom(now, -math.inf, (0.0, 0.0))
    return SwayRoom(now, _margin(edges, cx + best[0], cy + best[1]), best)


def shift_disks(
    feet_xy: Sequence[Point], centres_xy: Sequence[Point], radii: Sequence[float]
) -> list[Disk]:
    """Each foot's workspace as a set of body shifts: ``|foot - shift - centre| <= radius``."""
    return [
        (f[0] - c[0], f[1] - c[1], r) for f, c, r in zip(feet_xy, centres_xy, radii, strict=True)
    ]


def rooms(
    feet_xy: Sequence[Point],
    centres_xy: Sequence[Point],
    radii: Sequence[float],
    com_xy: Point,
    neighbours: Sequence[tuple[int, int]],
) -> list[SwayRoom]:
    """:func:`sway_room` of every leg of a four-foot stance."""
    disks = shift_disks(feet_xy, centres_xy, radii)
    return [sway_room(feet_xy, disks, com_xy, k, neighbours[k]) for k in range(len(feet_xy))]


def feet_step_toward(target: Point | None, speed_step: float) -> Point:
    """This tick's feet shift [m] (the opposite of the body's) toward the body shift
    ``target`` [m], ``speed_step`` [m] at most; zero without a target or when there."""
    if target is None:
        return (0.0, 0.0)
    dist = math.hypot(*target)
    if dist < 1e-9:
        return (0.0, 0.0)
    scale = min(dist, speed_step) / dist
    return (-target[0] * scale, -target[1] * scale)


#: Extra margin [m] over ``stability_margin`` a leg's best sway must reach to take the turn,
#: and to keep it (less, so that a margin hovering at the threshold does not pass the turn
#: back and forth), and to which the sway aims.
TAKE_EXTRA_M = 0.004
KEEP_EXTRA_M = 0.002
#: Extra margin [m] a landing foothold must leave the next leg, beyond what taking the turn
#: needs: the centre of mass moves with the legs, so a bare fit is lost by the landing.
FOOTHOLD_EXTRA_M = 0.01
#: Candidate footholds of a swing scored for the room they leave (the rest keep their order).
SCORED_CANDIDATES = 120


class Crawl:
    """The four-legged crawl's choices: which legs have room to lift, where to sway, and
    the order of a landing foothold's candidates (module docstring).

    Args:
        centres_xy: (4, 2) workspace axes [m], body frame.
        radii: (4,) workspace radii [m].
        neighbours: (4, 2) ring neighbours of each leg.
        stability_margin: the margin [m] a lift must leave.
    """

    def __init__(
        self,
        centres_xy: Sequence[Point],
        radii: Sequence[float],
        neighbours: Sequence[Sequence[int]],
        stability_margin: float,
    ) -> None:
        self._centres = [(float(x), float(y)) for x, y in centres_xy]
        self._radii = [float(r) for r in radii]
        self._neighbours = [(int(a), int(b)) for a, b in neighbours]
        self._margin = stability_margin

    def rooms(self, feet_xy: Sequence[Point], com_xy: Point) -> list[SwayRoom]:
        """The best sway of every leg of the four-foot stance ``feet_xy`` [m]."""
        return rooms(feet_xy, self._centres, self._radii, com_xy, self._neighbours)

    def liftable(self, found: Sequence[SwayRoom], holder: int | None) -> list[bool]:
        """Legs whose best sway reaches the margin (the turn's holder needs less)."""
        return [
            r.margin_best >= self._margin + (KEEP_EXTRA_M if k == holder else TAKE_EXTRA_M)
            for k, r in enumerate(found)
        ]

    def sway(self, room: SwayRoom, speed_step: float) -> tuple[float, float]:
        """This tick's feet shift [m] (the opposite of the body's) toward the least share of
        the best sway that reaches the margin, ``speed_step`` [m] at most; zero if no sway
        reaches it or none is needed."""
        return feet_step_toward(room.shift_for(self._margin + KEEP_EXTRA_M), speed_step)

    def foothold_order(
        self,
        leg: int,
        candidates_xy: Sequence[Point],
        feet_xy: Sequence[Point],
        com_xy: Point,
        next_leg: int,
        helping: bool,
        least_move: float,
    ) -> list[int]:
        """Indices of ``candidates_xy`` (nearest the AEP first) for ``leg``'s landing, those
        that leave ``next_leg`` room to lift first.

        Classes, each keeping the candidates' own order: room for ``next_leg`` with
        :data:`FOOTHOLD_EXTRA_M` to spare; when ``helping`` (``next_leg`` is stuck and
        ``leg`` steps for it), room for one of its ring neighbours instead; room without
        the spare (most room first); the others (most room for ``next_leg`` first when
        helping). A candidate within ``least_move`` [m] of the foot comes last: a step in
        place changes nothing.
        """
        need = self._margin + TAKE_EXTRA_M
        spare = need + FOOTHOLD_EXTRA_M
        helpers = [n for n in self._neighbours[next_leg] if n != leg]
        keyed: list[tuple[tuple[float, float], int]] = []
        fx, fy = feet_xy[leg]
        for idx, (cx, cy) in enumerate(candidates_xy[:SCORED_CANDIDATES]):
            if math.hypot(cx - fx, cy - fy) < least_move:
                keyed.append(((9.0, 0.0), idx))
                continue
            moved = list(feet_xy)
            moved[leg] = (cx, cy)
            disks = shift_disks(moved, self._centres, self._radii)

            def room(k: int, moved: list[Point] = moved, disks: list[Disk] = disks) -> float:
                return sway_room(moved, disks, com_xy, k, self._neighbours[k]).margin_best

            mine = room(next_leg)
            if mine >= spare:
                keyed.append(((1.0, 0.0), idx))
            elif helping and helpers and max(room(n) for n in helpers) >= spare:
                keyed.append(((2.0, 0.0), idx))
            elif mine >= need:
                keyed.append(((3.0, -mine), idx))
            else:
                keyed.append(((4.0, -mine if helping else 0.0), idx))
        keyed.sort(key=lambda item: item[0])
        return [i for _, i in keyed] + list(range(len(keyed), len(candidates_xy)))
