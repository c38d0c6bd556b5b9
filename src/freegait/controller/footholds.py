"""Where a leg steps (paper section 3): the intended AEP, and the search around it.

A swing aims at its intended AEP; when the ground refuses a foothold (the foot reaches the
bottom of its workspace without contact) the spot is remembered for that swing, in the
odometry frame, and the next candidate of a ring pattern around the AEP is tried, nearest
first; no candidate within ``hole_clearance`` of a refused spot is tried again, and those
farther than twice that are tried first. Every swing
ends: when no candidate is left or the swing's budget (time, refusals) runs out, it is
aborted and the foot goes back to its lift-off point, the one foothold known to bear. A
swing whose lift-off point does not bear (a re-step of a lost foothold, or a lift-off point
the ground refused on the way back) has nothing to go back to: it is never aborted and
searches on, its budget renewed once, until it lands; the deadlock recovery moves the body
meanwhile.

Out of a hole the foot climbs to ``clear_z``, which the controller computes from gravity and
the neighbours' footholds: with the body tilted toward the hole, a height fixed in the body
frame can stay below the hole's rim (docs/controller.md).
"""

from __future__ import annotations

from collections import deque

import numpy as np
from numpy.typing import NDArray

from freegait.controller.config import ControllerConfig
from freegait.controller.odometry import Odometry
from freegait.controller.perception import FootholdClassifier, accepted_first
from freegait.controller.plan import INSIDE_WALL_M
from freegait.controller.swing import Swing, SwingPhase, search_pattern
from freegait.robot.workspace import CylinderWorkspaces

Array = NDArray[np.float64]

#: A retry out of a hole lifts this share of the step height above the surrounding ground
#: (all of it: on rough ground a lower hop drags the foot against the hole's rim).
RETRY_LIFT_SHARE = 1.0
#: A swing already lowering is restarted on a new command when its target moved by more than
#: this share of the search pattern's ring spacing.
RETARGET_SHARE = 0.5
#: Candidates farther than this many clearances from every refused spot are tried first.
PREFERRED_CLEARANCE_SHARE = 2.0
#: Felt footholds within this share of the search radius of the intended AEP are tried
#: first once the ground refused a swing.
KNOWN_FOOTHOLD_SHARE = 0.5
#: Most refused spots remembered per swing (the refusal budget keeps it far smaller).
MAX_REFUSED = 64


class FootholdSearch:
    """Chooses footholds for swinging legs, handles refusals and ends failing swings.

    Attributes:
        retries: footholds refused by the ground since reset.
        aborts: swings aborted back to their lift-off points since reset.
    """

    def __init__(
        self,
        config: ControllerConfig,
        refs: Array,
        workspaces: CylinderWorkspaces,
        top_z: Array,
        odometry: Odometry,
    ) -> None:
        self._config = config
        self._refs = refs
        self._ws = workspaces
        self._top_z = top_z
        self._odometry = odometry
        self._pattern = search_pattern(config.search_radius, config.search_rings)
        self._spacing = config.search_radius / config.search_rings
        self.retries = 0
        self.aborts = 0
        #: Spots (x, y) [m] in the odometry frame where any foot found no ground, newest
        #: last: offered to every later swing, so the legs that follow over the same ground
        #: do not probe the same holes.
        self.felt_holes: deque[tuple[float, float]] = deque(maxlen=max(config.hole_memory, 1))
        #: Spots (x, y) [m] in the odometry frame where a foot stood and bore, newest last:
        #: a search that the ground refused tries those near its intended AEP first.
        self.felt_footholds: deque[tuple[float, float]] = deque(
            maxlen=max(config.hole_memory, 1)
        )
        #: Footholds seen (controller/perception.py): accepted candidates are tried first.
        self.classifier: FootholdClassifier | None = None
        # The felt holes in the body frame, kept while neither they nor the pose change:
        # every supporting leg asks for them each tick (best_foothold).
        self._holes_in_body: tuple[tuple[tuple[float, float], ...], bytes, Array] | None = None

    def reset(self) -> None:
        self.retries = 0
        self.aborts = 0
        self.felt_holes.clear()
        self.felt_footholds.clear()

    def remember_foothold(self, point_in_body: Array) -> None:
        """A foot lifts off a foothold that bore it (body frame [m]): remember the spot."""
        if self._config.hole_memory:
            spot = self._odometry.body_to_odometry_xy(np.asarray(point_in_body)[None, :2])[0]
            self.felt_footholds.append((float(spot[0]), float(spot[1])))

    def start_swing(self, leg: int, foot: Array, intended: Array) -> Swing:
        """A new swing of ``leg`` from ``foot`` toward ``intended`` (body frame [m])."""
        foot = foot.copy()
        apex = min(
            max(foot[2], self._refs[leg, 2]) + self._config.step_height, self._top_z[leg]
        )
        intended = intended.copy()
        return Swing(
            foot=foot,
            liftoff=foot.copy(),
            intended=intended,
            candidates=self.candidates(leg, intended, []),
            apex_z=apex,
        )

    def retarget(self, leg: int, swing: Swing, intended: Array) -> None:
        """A new command moved the AEP: aim anew; a lowering foot far off its target restarts."""
        swing.intended = intended.copy()
        if swing.aborting:
            return
        swing.candidates = self._search_candidates(leg, swing)
        off_target = np.hypot(*(swing.target[:2] - swing.foot[:2])) > RETARGET_SHARE * self._spacing
        if swing.phase is SwingPhase.LOWER and off_target:
            swing.restart()

    def candidates(self, leg: int, intended: Array, refused_xy: list[tuple[float, float]]) -> Array:
        """Footholds around the intended AEP, nearest first, inside the workspace, clear by
        ``hole_clearance`` of every spot this swing refused and of the holes the feet felt
        before (when that leaves any candidate)."""
        if self._config.hole_memory and self.felt_holes:
            known = self._candidates(leg, intended, [*refused_xy, *self.felt_holes])
            if len(known):
                return known
        return self._candidates(leg, intended, refused_xy)

    def _search_candidates(self, leg: int, swing: Swing) -> Array:
        """The candidates of a swing; once the ground has refused it, the footholds felt
        before that lie near its intended AEP come first (nearest first): each probe of
        unknown ground costs a climb, a hop and a descent."""
        options = self.candidates(leg, swing.intended, swing.refused_xy)
        if not (swing.retries and self._config.hole_memory and self.felt_footholds):
            return options
        known = self._candidates_at(
            leg, swing.intended, self._odometry.odometry_to_body_xy(
                np.array(self.felt_footholds)
            ), [*swing.refused_xy, *self.felt_holes],
        )
        return np.concatenate([known, options]) if len(known) else options

    def _candidates_at(
        self, leg: int, intended: Array, spots_xy: Array, refused_xy: list[tuple[float, float]]
    ) -> Array:
        """Known footholds ``spots_xy`` (k, 2) [m] (body frame) within
        :data:`KNOWN_FOOTHOLD_SHARE` of the search radius of ``intended``, inside the
        workspace and clear of every refused spot, nearest to ``intended`` first."""
        gap = np.hypot(spots_xy[:, 0] - intended[0], spots_xy[:, 1] - intended[1])
        ok = (gap <= KNOWN_FOOTHOLD_SHARE * self._config.search_radius) & self._inside(
            leg, spots_xy
        )
        if refused_xy:
            ok &= self._nearest_refused(spots_xy, refused_xy) > self._config.hole_clearance
        order = np.argsort(gap[ok], kind="stable")
        pts = np.empty((len(order), 3))
        pts[:, :2] = spots_xy[ok][order]
        pts[:, 2] = intended[2]
        return pts

    def _inside(self, leg: int, points: Array) -> NDArray[np.bool_]:
        """Which of ``points`` (k, >= 2) [m] (body frame) lie inside leg ``leg``'s workspace
        cylinder, ``INSIDE_WALL_M`` clear of its wall."""
        centre = self._ws.centre[leg]
        inside: NDArray[np.bool_] = (
            np.hypot(points[:, 0] - centre[0], points[:, 1] - centre[1]) - self._ws.radius[leg]
            <= -INSIDE_WALL_M
        )
        return inside

    def _nearest_refused(
        self, points: Array, refused_xy: list[tuple[float, float]], bad: Array | None = None
    ) -> Array:
        """Distance [m] from each of ``points`` (k, >= 2) (body frame) to the nearest of
        the non-empty ``refused_xy`` (odometry frame), or of ``bad`` (body frame) when
        given."""
        if bad is None:
            bad = self._odometry.odometry_to_body_xy(np.array(refused_xy))
        near: Array = np.min(
            np.hypot(points[:, None, 0] - bad[None, :, 0], points[:, None, 1] - bad[None, :, 1]),
            axis=1,
        )
        return near

    def best_foothold(self, leg: int, intended: Array) -> Array | None:
        """The first foothold a swing toward ``intended`` would try, or None when neither
        the felt holes nor a classifier move it off the intended point (no memory, or none
        near, and nothing seen)."""
        if self.classifier is not None:
            seen = self.candidates(leg, intended, [])
            return seen[0] if len(seen) else None
        if not (self._config.hole_memory and self.felt_holes):
            return None
        holes = self._felt_holes_body()
        # The pattern's first point is the intended point itself: when it is inside the
        # workspace and far from every felt hole, it comes first (as _candidates finds).
        point = intended[None, :]
        if self._inside(leg, point)[0]:
            near = self._nearest_refused(point, [], holes)[0]
            if near > PREFERRED_CLEARANCE_SHARE * self._config.hole_clearance:
                return intended.copy()
        known = self.candidates(leg, intended, [])
        return known[0] if len(known) else None

    def _felt_holes_body(self) -> Array:
        """The felt holes (k, 2) [m] in the body frame."""
        felt = tuple(self.felt_holes)
        pose = self._odometry.pose.tobytes()
        cached = self._holes_in_body
        if cached is None or cached[0] != felt or cached[1] != pose:
            holes = self._odometry.odometry_to_body_xy(np.array(felt))
            cached = (felt, pose, holes)
            self._holes_in_body = cached
        return cached[2]

    def _candidates(
        self, leg: int, intended: Array, refused_xy: list[tuple[float, float]]
    ) -> Array:
        pts = np.empty((len(self._pattern), 3))
        pts[:, :2] = intended[:2] + self._pattern
        pts[:, 2] = intended[2]
        ok = self._inside(leg, pts)
        if not refused_xy:
            return accepted_first(pts[ok], self.classifier)
        near = self._nearest_refused(pts, refused_xy)
        # A refused spot says the ground is likely missing around it too: candidates farther
        # than twice the clearance come first, then those merely clear of it.
        clearance = self._config.hole_clearance
        ok &= near > clearance
        far = near > PREFERRED_CLEARANCE_SHARE * clearance
        return accepted_first(np.concatenate([pts[ok & far], pts[ok & ~far]]), self.classifier)

    def over_budget(self, swing: Swing) -> bool:
        """The swing has used up its time or its refusals."""
        cfg = self._config
        return swing.age >= cfg.swing_budget_time or swing.retries >= cfg.swing_budget_refusals

    def abort(self, leg: int, swing: Swing) -> bool:
        """Give up the search: the foot returns to its lift-off point and lands there.

        Returns whether the swing was aborted now: not when it already was, nor when its
        lift-off point does not bear (it searches on).
        """
        if swing.aborting or not swing.liftoff_bears:
            return False
        self.aborts += 1
        swing.aborting = True
        swing.candidates = np.empty((0, 3))
        if swing.phase is SwingPhase.LOWER:
            swing.restart(retry=True)
        return True

    def refuse(
        self, leg: int, swing: Swing, sensed_foot: Array, clear_z: float | None = None
    ) -> None:
        """No ground under the foot: remember the spot and try the next foothold.

        The spot is where the foot was sensed (``sensed_foot``, body frame [m]), not where it
        was sent: a foot held back by a hole's wall must not mark the solid ground it was
        sent to as refused. ``clear_z`` [m] (body frame) is the height that clears the
        ground around the hole; the foot climbs at least that high before it moves on.
        """
        self.retries += 1
        swing.retries += 1
        if not swing.aborting:
            self._remember_refused(swing, sensed_foot)
        else:
            self._remember_lost(swing, sensed_foot)
            # Even the lift-off point was refused (the ground changed): nothing is known to
            # bear, so search anew with what this swing has learnt and a fresh budget (once:
            # such a swing is never aborted again).
            swing.aborting = False
            swing.liftoff_bears = False
            swing.retries = 0
            swing.age = 0.0
        swing.candidates = self._search_candidates(leg, swing)
        if not len(swing.candidates) and not swing.liftoff_bears:
            # Every candidate is near a refused spot: keep only the newest and the lost
            # lift-off spot, and search again.
            lost = swing.refused_xy[0]
            swing.refused_xy = [lost, swing.refused_xy[-1]][: len(swing.refused_xy)]
            swing.candidates = self.candidates(leg, swing.intended, swing.refused_xy)
        if not len(swing.candidates) or self.over_budget(swing):
            self.abort(leg, swing)
        self._climb(leg, swing, clear_z)
        swing.restart(retry=True)

    def _climb(self, leg: int, swing: Swing, clear_z: float | None) -> None:
        """Out of a hole, the foot rises a whole step height over the surrounding ground
        (at about the reference height, or ``clear_z`` when higher) before it moves on."""
        nominal = (
            max(swing.liftoff[2], self._refs[leg, 2]) + RETRY_LIFT_SHARE * self._config.step_height
        )
        if clear_z is not None:
            nominal = max(nominal, clear_z)
        swing.apex_z = min(nominal, self._top_z[leg])

    def forget_foothold(self, leg: int, swing: Swing, clear_z: float | None = None) -> None:
        """The swing starts from a foothold that was lost: its lift-off spot is refused
        for this swing and remembered as a felt hole, and it does not bear; the foot climbs
        out as from a refused spot (``clear_z``, see :meth:`refuse`)."""
        self._remember_lost(swing, swing.liftoff)
        swing.liftoff_bears = False
        swing.candidates = self.candidates(leg, swing.intended, swing.refused_xy)
        self._climb(leg, swing, clear_z)
        # Straight up first: a foot that slid into a hole and moves toward its target while
        # still in it is pressed against the hole's wall and held there by friction.
        swing.retrying = True

    def _remember_lost(self, swing: Swing, point_in_body: Array) -> None:
        """Remember the lost lift-off spot under ``point_in_body`` as refused, first in the
        swing's list, where trimming keeps it."""
        self._remember_refused(swing, point_in_body)
        swing.refused_xy.insert(0, swing.refused_xy.pop())

    def _remember_refused(self, swing: Swing, point_in_body: Array) -> None:
        """Add the ground spot under ``point_in_body`` [m] to the swing's refused spots and
        to the felt holes, in the odometry frame."""
        spot = self._odometry.body_to_odometry_xy(np.asarray(point_in_body)[None, :2])[0]
        swing.refused_xy.append((float(spot[0]), float(spot[1])))
        excess = len(swing.refused_xy) - MAX_REFUSED
        if excess > 0:
            kept = 0 if swing.liftoff_bears else 1  # a lost lift-off spot stays refused
            del swing.refused_xy[kept : kept + excess]
        if self._config.hole_memory:
            self.felt_holes.append(swing.refused_xy[-1])

    def look_again(self, swing: Swing) -> None:
        """A carried foot's target, judged again by the classifier: once rejected, the
        accepted candidates go first (the body moved the target over the ground). Neither
        a lowering foot nor a return to the lift-off point is redirected."""
        if self.classifier is None or len(swing.candidates) < 2:
            return
        if swing.phase is SwingPhase.LOWER or swing.aborting:
            return
        if not bool(self.classifier(swing.candidates[:1])[0]):
            swing.candidates = accepted_first(swing.candidates, self.classifier)

    def catch_target(self, leg: int, swing: Swing) -> None:
        """The catch reflex lowers the foot at once onto the candidate nearest to it that was
        not refused, or onto its lift-off point."""
        if swing.aborting:
            options = np.empty((0, 3))
        else:
            options = self.candidates(leg, swing.intended, swing.refused_xy)
        if len(options):
            nearest = int(np.argmin(np.hypot(*(options[:, :2] - swing.foot[:2]).T)))
            swing.candidates = options[nearest : nearest + 1].copy()
            swing.candidates[0, 2] = swing.liftoff[2]
        else:
            swing.candidates = np.empty((0, 3))
            swing.aborting = True
        swing.retrying = True
        swing.catches += 1
        swing.set_phase(SwingPhase.LOWER)
