"""Planning a four-legged crawl a few steps ahead: which leg steps next, and where it lands.

The greedy crawl (controller/crawl.py) chooses one lift at a time, and a landing that suits
the next lift can leave the one after it with no room at all: from some stances every leg
but one is pinned at its workspace's wall and that leg's landings free none of them
(docs/mujoco.md, "Random initial stances"). This planner looks ``depth`` steps ahead.

Planar, in the body frame at planning time, with the feet fixed on the ground and the body
free to move by a shift ``b``:

- the shifts that keep every supporting foot in its workspace cylinder are the
  intersection of four disks (``crawl.shift_disks``);
- leg ``k`` may lift at ``b`` when, in addition, the centre of mass moved by ``b`` keeps
  ``margin`` over the triangle of the other three feet: three half-planes;
- before each lift the body sways to the point of that set farthest along the commanded
  direction ``u`` (progress and sway at once), and the leg lands in its workspace at that
  body position, at one of a fixed pattern of points;
- a plan is worth the farthest the body can then go along ``u`` while every foot stays in
  its workspace.

A beam search over those steps returns the best plan; the crawl takes its first step and
plans again once a foot has moved. The maximum of a
linear function over an intersection of disks and half-planes is found exactly
(:func:`farthest`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from freegait.controller.crawl import Disk, Point, circle_crossings, shift_disks, triangle_edges

#: Slack [m] of the membership tests.
TOL_M = 1e-9

#: A half-plane ``nx * x + ny * y >= h`` of body shifts, ``(nx, ny)`` a unit vector.
HalfPlane = tuple[float, float, float]

#: Weight of the feet's mean room ahead in a plan's worth, beside the body's reach: among
#: plans the slowest foot limits alike, the one whose other feet stand farther ahead.
SPARE_WEIGHT = 0.25

#: Landing points tried in a workspace: (share of the radius, number of bearings).
LANDING_RINGS: tuple[tuple[float, int], ...] = ((0.0, 1), (0.5, 6), (0.9, 12))


def _feasible(disks: Sequence[Disk], planes: Sequence[HalfPlane], x: float, y: float) -> bool:
    for qx, qy, r in disks:
        if (x - qx) ** 2 + (y - qy) ** 2 > (r + TOL_M) ** 2:
            return False
    return all(nx * x + ny * y >= h - TOL_M for nx, ny, h in planes)


def farthest(
    disks: Sequence[Disk], planes: Sequence[HalfPlane], u: Point
) -> Point | None:
    """The point of the disks' and half-planes' intersection farthest along ``u``, or
    ``None`` if it is empty.

    The set is compact and convex, so a linear function peaks on its boundary at a disk's
    own extreme point or at a corner: two circles, a circle and a line, or two lines
    crossing (where a line's whole edge is optimal, its corners are too).
    """
    ux, uy = u
    points = [(qx + r * ux, qy + r * uy) for qx, qy, r in disks]
    points += _corners(disks, planes)
    best: Point | None = None
    best_value = -math.inf
    for x, y in points:
        value = ux * x + uy * y
        if value > best_value and _feasible(disks, planes, x, y):
            best, best_value = (x, y), value
    return best


def _corners(disks: Sequence[Disk], planes: Sequence[HalfPlane]) -> list[Point]:
    """Where two of the boundaries cross: two circles, a circle and a line, two lines."""
    points = circle_crossings(disks)
    for qx, qy, r in disks:
        for nx, ny, h in planes:
            d = nx * qx + ny * qy - h
            if abs(d) > r:
                continue
            half = math.sqrt(max(r * r - d * d, 0.0))
            fx, fy = qx - d * nx, qy - d * ny
            points += [(fx - half * ny, fy + half * nx), (fx + half * ny, fy - half * nx)]
    for i, (ax, ay, ah) in enumerate(planes):
        for bx, by, bh in planes[i + 1:]:
            det = ax * by - ay * bx
            if abs(det) < 1e-12:
                continue
            points.append(((ah * by - ay * bh) / det, (ax * bh - ah * bx) / det))
    return points


def lift_planes(
    feet_xy: Sequence[Point], com_xy: Point, leg: int, margin: float
) -> list[HalfPlane]:
    """The body shifts at which lifting ``leg`` leaves the centre of mass ``margin`` [m]
    inside the triangle of the other three feet: ``n . (com + b) - c >= margin`` for each
    of the triangle's edges."""
    tri = [feet_xy[i] for i in range(len(feet_xy)) if i != leg]
    cx, cy = com_xy
    return [(nx, ny, c + margin - nx * cx - ny * cy) for nx, ny, c in triangle_edges(tri)]


@dataclass(frozen=True)
class PlannedStep:
    """One step of a plan.

    Attributes:
        leg: the leg that steps.
        landing: where it lands (x, y) [m], body frame at planning time.
        body: the body's shift (x, y) [m] from where it was at planning time when it lifts.
    """

    leg: int
    landing: Point
    body: Point


@dataclass(frozen=True)
class CrawlPlan:
    """The best plan found.

    Attributes:
        steps: its steps, first to last (it may stop before the depth asked).
        progress: how far [m] along the commanded direction the body can go after them.
    """

    steps: tuple[PlannedStep, ...]
    progress: float

    @property
    def first(self) -> PlannedStep:
        return self.steps[0]


@dataclass(frozen=True)
class _Node:
    feet: tuple[Point, ...]
    steps: tuple[PlannedStep, ...]
    reach: float
    value: float

    @property
    def last(self) -> int:
        return self.steps[-1].leg if self.steps else -1



class CrawlPlanner:
    """Beam search over the crawl's next steps (module docstring).

    Args:
        centres_xy: (4, 2) workspace axes [m], body frame.
        radii: (4,) workspace radii [m].
        margin: the static margin [m] a lift must leave.
        depth: steps planned ahead.
        beam: plans kept at each depth.
    """

    def __init__(
        self,
        centres_xy: Sequence[Point],
        radii: Sequence[float],
        margin: float,
        depth: int = 4,
        beam: int = 40,
    ) -> None:
        self._centres = [(float(x), float(y)) for x, y in centres_xy]
        self._radii = [float(r) for r in radii]
        self._margin = margin
        self._depth = depth
        self._beam = beam
        self._pattern = [
            (share * math.cos(2.0 * math.pi * j / n), share * math.sin(2.0 * math.pi * j / n))
            for share, n in LANDING_RINGS
            for j in range(n)
        ]

    def _disks(self, feet: Sequence[Point]) -> list[Disk]:
        return shift_disks(feet, self._centres, self._radii)

    def _spare(self, feet_xy: Sequence[Point], u: Point) -> float:
        """The mean over the feet of how far [m] along ``u`` the body could go for that foot
        alone."""
        return sum(
            u[0] * (fx - cx) + u[1] * (fy - cy) + r
            for (fx, fy), (cx, cy), r in zip(feet_xy, self._centres, self._radii, strict=True)
        ) / len(feet_xy)

    def reach(self, feet_xy: Sequence[Point], u: Point) -> float:
        """How far [m] the body can move along ``u`` (on the line through where it is: the
        balance holds it to the commanded path) with every foot in its workspace; ``-inf``
        if no point of that line keeps them all in."""
        ux, uy = u
        low, high = -math.inf, math.inf
        for qx, qy, r in self._disks(feet_xy):
            across = -uy * qx + ux * qy
            if abs(across) > r:
                return -math.inf
            along = ux * qx + uy * qy
            half = math.sqrt(r * r - across * across)
            low, high = max(low, along - half), min(high, along + half)
        return high if high >= low else -math.inf

    def lift_target(
        self, feet_xy: Sequence[Point], com_xy: Point, leg: int, u: Point,
        margin: float | None = None,
    ) -> Point | None:
        """Where the crawl sways to lift ``leg``: the body shift farthest along ``u`` that
        leaves the lift ``margin`` [m] (the planner's own by default) with every foot in its
        workspace, or ``None`` if there is none."""
        planes = lift_planes(feet_xy, com_xy, leg, self._margin if margin is None else margin)
        return farthest(self._disks(feet_xy), planes, u)

    def plan(
        self,
        feet_xy: Sequence[Point],
        com_xy: Point,
        u: Point,
        legs: Sequence[int] | None = None,
        body_now: bool = False,
        least_move: float = 0.0,
        left: dict[int, Point] | None = None,
    ) -> CrawlPlan | None:
        """The best plan from the four-foot stance ``feet_xy`` [m] toward
        the unit direction ``u`` (body frame), or ``None`` if no leg may lift.

        ``legs``: the legs the first step may move (all by default). ``body_now``: the first
        leg lifts with the body where it is (the lift is happening) instead of after the
        body has moved on. ``least_move`` [m]: a landing nearer than this to the foot is a
        step in place, not tried; nor is a first landing this near to where that leg stood
        before its last step (``left``, by leg [m]): undoing a step leads round in a loop.
        """
        start = tuple((float(x), float(y)) for x, y in feet_xy)
        first_legs = range(len(start)) if legs is None else legs
        nodes = [_Node(start, (), -math.inf, -math.inf)]
        ends: list[_Node] = []
        for level in range(self._depth):
            children: list[_Node] = []
            for node in nodes:
                for k in (first_legs if level == 0 else range(len(start))):
                    if k == node.last:
                        continue
                    if level == 0 and body_now:
                        body: Point | None = (0.0, 0.0)
                    else:
                        body = self.lift_target(node.feet, com_xy, k, u)
                    if body is None:
                        continue
                    back = (left or {}).get(k) if level == 0 else None
                    children += self._landings(node, k, body, u, least_move, back)
            if not children:
                break
            children.sort(key=lambda n: -n.value)
            nodes = _distinct(children, self._beam)
            ends += nodes
        # A plan may stop at any depth; the best one whose last stance still lets some leg
        # lift (else it is a trap), the shorter of two alike.
        ends.sort(key=lambda n: (-round(n.value, 6), len(n.steps)))
        for node in ends:
            if any(self.lift_target(node.feet, com_xy, k, u) is not None
                   for k in range(len(start)) if k != node.last):
                return CrawlPlan(node.steps, node.reach)
        return None

    def _landings(
        self, node: _Node, leg: int, body: Point, u: Point, least_move: float,
        back: Point | None,
    ) -> list[_Node]:
        cx = body[0] + self._centres[leg][0]
        cy = body[1] + self._centres[leg][1]
        r = self._radii[leg] * (1.0 - 1e-6)
        out = []
        for ox, oy in self._pattern:
            landing = (cx + r * ox, cy + r * oy)
            fx, fy = node.feet[leg]
            if math.hypot(landing[0] - fx, landing[1] - fy) < least_move:
                continue
            if back is not None and math.hypot(landing[0] - back[0],
                                               landing[1] - back[1]) < least_move:
                continue
            feet = (*node.feet[:leg], landing, *node.feet[leg + 1:])
            reach = self.reach(feet, u)
            if reach == -math.inf:
                continue
            value = reach + SPARE_WEIGHT * self._spare(feet, u)
            out.append(_Node(feet, (*node.steps, PlannedStep(leg, landing, body)), reach, value))
        return out


def _distinct(nodes: list[_Node], keep: int) -> list[_Node]:
    """The first ``keep`` of ``nodes`` (best first) with distinct stances (to 1 mm)."""
    seen: set[tuple[int, ...]] = set()
    out = []
    for node in nodes:
        key = tuple(round(v * 1000.0) for p in node.feet for v in p)
        if key in seen:
            continue
        seen.add(key)
        out.append(node)
        if len(out) == keep:
            break
    return out
