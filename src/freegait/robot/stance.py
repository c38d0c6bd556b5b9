"""The reference stance and workspaces of an imported robot, chosen from its legs' reach.

Each leg's reference foot lies along its rest direction (mount to foot with the joints at
mid-range, seen from above) at a horizontal reach ``r`` from its mount and a depth ``h``
(the standing height) under the body frame. Over a grid of ``(h, r)`` the largest workspace
radius every leg reaches all round (bisection on the cylinder's surface points, through the
legs' own inverse kinematics, neighbours' cylinders kept apart) is found. The stance is
the lowest one whose workspace radius is at least :data:`MIN_RADIUS` leg lengths, at the
reach giving it the widest workspace (a low body with the feet spread wide tips least; in
MuJoCo the PhantomX tracks its path three times better at 0.10 m than at 0.15 m). The
body's underside keeps a clearance of :data:`CLEARANCE` leg lengths, the workspace spans
:data:`HEIGHT_FRACTION` leg lengths above and below its reference. Any of
``standing_height``, ``reach``, ``workspace_radius``, ``workspace_below``,
``workspace_above`` may be fixed by the scenario's ``[robot]`` table.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from freegait import validation
from freegait.errors import RobotModelError
from freegait.robot.chain import ChainArrays, ChainLeg

#: Body underside clearance over the ground, as a fraction of the leg length.
CLEARANCE = 0.3
#: Workspace height above and below the reference, as a fraction of the leg length.
HEIGHT_FRACTION = 0.21
#: Grid sizes over standing height and reach; bisection steps of the workspace radius.
GRID = 9
BISECTIONS = 6
#: Workspace radius, as a fraction of the leg length, that the stance must leave at least.
MIN_RADIUS = 0.15
#: Gap [m] kept between neighbouring workspaces.
NEIGHBOUR_GAP = 0.004

OVERRIDES = ("standing_height", "reach", "workspace_radius", "workspace_below",
             "workspace_above")


@dataclass(frozen=True)
class Stance:
    """The chosen stance: standing height, reach [m], workspace cylinder [m]."""

    standing_height: float
    reach: float
    workspace_radius: float
    workspace_below: float
    workspace_above: float
    rest_yaw: tuple[float, ...]

    def references(self, legs: tuple[ChainLeg, ...]) -> np.ndarray:
        """Reference feet (n, 3) [m] in the body frame."""
        return _references(legs, np.array(self.rest_yaw), self.standing_height, self.reach)


def _references(legs: tuple[ChainLeg, ...], yaw: np.ndarray, h: float | np.ndarray,
                r: float | np.ndarray) -> np.ndarray:
    mount = np.array([leg.mount_in_body for leg in legs])
    h, r = np.asarray(h)[..., None], np.asarray(r)[..., None]
    return np.stack([mount[:, 0] + r * np.cos(yaw), mount[:, 1] + r * np.sin(yaw),
                     np.broadcast_to(-h, np.broadcast_shapes(h.shape, yaw.shape))], axis=-1)


def rest_yaw(legs: tuple[ChainLeg, ...]) -> np.ndarray:
    """Each leg's rest direction [rad] about body z (mount to foot at mid-range joints)."""
    arrays = ChainArrays.from_legs(legs)
    feet = arrays.fk(0.5 * (arrays.q_min + arrays.q_max))
    mount = np.array([leg.mount_in_body for leg in legs])
    d = feet[:, :2] - mount[:, :2]
    radial = mount[:, :2]
    use = np.linalg.norm(d, axis=1) > 1e-3
    d = np.where(use[:, None], d, radial)
    return np.arctan2(d[:, 1], d[:, 0])


def leg_length(legs: tuple[ChainLeg, ...]) -> float:
    """Mean femur + tibia length [m]."""
    return float(np.mean([leg.link_lengths[1] + leg.link_lengths[2] for leg in legs]))


def _ring_samples(radius: np.ndarray, below: float, above: float) -> np.ndarray:
    """Offsets (..., m, 3) of test points on a cylinder of each ``radius``."""
    a = np.linspace(0.0, 2 * math.pi, 8, endpoint=False)
    pts = [np.zeros((*radius.shape, 1, 3))]
    for dz in (-below, 0.0, above):
        ring = np.stack([np.cos(a), np.sin(a), np.zeros_like(a)], axis=-1)
        off = radius[..., None, None] * ring + [0.0, 0.0, dz]
        pts.append(off)
        pts.append(np.broadcast_to([0.0, 0.0, dz], (*radius.shape, 1, 3)))
    return np.concatenate(pts, axis=-2)


def _reachable(arrays: ChainArrays, refs: np.ndarray, radius: np.ndarray, below: float,
               above: float) -> np.ndarray:
    """Whether every leg reaches its whole cylinder, per candidate: refs (c, n, 3)."""
    off = _ring_samples(radius, below, above)  # (c, m, 3)
    pts = refs[:, None, :, :] + off[:, :, None, :]  # (c, m, n, 3)
    _, ok = arrays.ik(pts)
    return np.asarray(ok.all(axis=(1, 2)))


def _neighbour_limit(refs: np.ndarray) -> np.ndarray:
    nxt = np.roll(refs, -1, axis=-2)
    gap = np.linalg.norm((refs - nxt)[..., :2], axis=-1)
    return np.asarray(np.min(gap, axis=-1) / 2 - NEIGHBOUR_GAP)


def _number(overrides: Mapping[str, float], key: str) -> float | None:
    value = overrides.get(key)
    if value is None:
        return None
    return validation.real(value, f"robot.{key}", lo=0.0, lo_open=True, unit="m",
                           error=RobotModelError)


def _pick(heights: np.ndarray, radius: np.ndarray, enough: float) -> int:
    """The lowest stance with a workspace radius of at least ``enough`` (its widest-workspace
    reach), or the widest workspace of all if none has that much."""
    wide = np.flatnonzero(radius >= enough)
    if not len(wide):
        return int(np.argmax(radius))
    low = heights[wide].min()
    at_low = wide[np.isclose(heights[wide], low)]
    return int(at_low[np.argmax(radius[at_low])])


def choose_stance(legs: tuple[ChainLeg, ...], underside: float,
                  overrides: Mapping[str, float] | None = None) -> Stance:
    """The stance of module docstring for legs in ring order; ``underside`` = body's min z."""
    over = dict(overrides or {})
    for key in over:
        if key not in OVERRIDES:
            raise RobotModelError(f"robot.{key}", f"unknown field; allowed: model, "
                                  f"{', '.join(OVERRIDES)}")
    length = leg_length(legs)
    yaw = rest_yaw(legs)
    arrays = ChainArrays.from_legs(legs)
    below = _number(over, "workspace_below") or HEIGHT_FRACTION * length
    above = _number(over, "workspace_above") or HEIGHT_FRACTION * length
    h_fix, r_fix = _number(over, "standing_height"), _number(over, "reach")
    h_lo = max(-underside, 0.0) + CLEARANCE * length
    hs = np.array([h_fix]) if h_fix else np.linspace(h_lo, h_lo + length, GRID)
    rs = np.array([r_fix]) if r_fix else np.linspace(0.1 * length, length, GRID)
    hh, rr = (g.ravel() for g in np.meshgrid(hs, rs, indexing="ij"))
    refs = _references(legs, yaw, hh, rr)  # (c, n, 3)
    hi = np.minimum(_neighbour_limit(refs), 0.5 * length)
    centre_ok = _reachable(arrays, refs, np.zeros(len(hh)), below, above) & (hi > 0)
    hh, rr, refs, hi = hh[centre_ok], rr[centre_ok], refs[centre_ok], hi[centre_ok]
    lo = np.zeros(len(hh))
    if not len(hh):
        raise RobotModelError(
            "robot.legs", f"no stance found: with the body's underside {CLEARANCE:g} leg "
            f"lengths ({CLEARANCE * length:.3f} m) above the ground, the legs cannot reach the "
            f"ground with {below:.3f} m of workspace below and {above:.3f} m above")
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        ok = _reachable(arrays, refs, mid, below, above)
        lo, hi = np.where(ok, mid, lo), np.where(ok, hi, mid)
    pick = _pick(hh, lo, MIN_RADIUS * length)
    radius = _number(over, "workspace_radius") or 0.95 * float(lo[pick])
    return Stance(float(hh[pick]), float(rr[pick]), radius, below, above,
                  tuple(float(v) for v in yaw))


def check_ground_reach(legs: tuple[ChainLeg, ...], underside: float) -> None:
    """Refuse a leg whose foot cannot get :data:`CLEARANCE` leg lengths under the body."""
    length = leg_length(legs)
    need = min(underside, 0.0) - CLEARANCE * length
    grid = np.linspace(0.0, 1.0, 11)
    frac = np.stack(np.meshgrid(grid, grid, grid, indexing="ij"), axis=-1).reshape(-1, 1, 3)
    arrays = ChainArrays.from_legs(legs)
    q = arrays.q_min + frac * (arrays.q_max - arrays.q_min)  # (m, n, 3)
    lowest = arrays.fk(q)[..., 2].min(axis=0)
    for leg, z in zip(legs, lowest, strict=True):
        if z > need:
            raise RobotModelError(
                f"robot.legs.{leg.name}",
                f"the foot reaches at most {-z:.3f} m below the body frame, but the ground "
                f"must be {-need:.3f} m below it (body underside {-underside:.3f} m down plus "
                f"{CLEARANCE:g} leg lengths): the leg cannot reach the ground")
