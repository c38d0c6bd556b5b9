"""Where a leg steps (paper section 3): the intended AEP, and the search around it.

A swing aims at its intended AEP; when the ground refuses a foothold (the foot reaches the
bottom of its workspace without contact) the spot is remembered and the next candidate of a
ring pattern around the AEP is tried, nearest first and clear of refused spots first.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from freegait.controller.config import ControllerConfig
from freegait.controller.plan import INSIDE_WALL_M
from freegait.controller.swing import Swing, SwingPhase, search_pattern
from freegait.robot.workspace import CylinderWorkspaces

Array = NDArray[np.float64]

#: Candidates closer to a refused spot than this share of ``hole_clearance`` are dropped.
REFUSED_EXCLUSION_SHARE = 0.3
#: A retry out of a hole lifts this share of the step height above the surrounding ground.
RETRY_LIFT_SHARE = 0.5
#: A swing already lowering is restarted on a new command when its target moved by more than
#: this share of the search pattern's ring spacing.
RETARGET_SHARE = 0.5


class FootholdSearch:
    """Chooses footholds for swinging legs and handles refusals.

    Attributes:
        retries: footholds refused by the ground since reset.
    """

    def __init__(
        self,
        config: ControllerConfig,
        refs: Array,
        workspaces: CylinderWorkspaces,
        top_z: Array,
    ) -> None:
        self._config = config
        self._refs = refs
        self._ws = workspaces
        self._top_z = top_z
        self._pattern = search_pattern(config.search_radius, config.search_rings)
        self._spacing = config.search_radius / config.search_rings
        self.retries = 0

    def reset(self) -> None:
        self.retries = 0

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
        swing.candidates = self.candidates(leg, swing.intended, swing.refused)
        off_target = np.hypot(*(swing.target[:2] - swing.foot[:2])) > RETARGET_SHARE * self._spacing
        if swing.phase is SwingPhase.LOWER and off_target:
            swing.restart()

    def candidates(self, leg: int, intended: Array, refused: list[Array]) -> Array:
        """Footholds around the intended AEP, nearest first, inside the workspace, not refused."""
        pts = np.empty((len(self._pattern), 3))
        pts[:, :2] = intended[:2] + self._pattern
        pts[:, 2] = intended[2]
        n_legs = len(self._refs)
        ok = (
            self._ws.horizontal_excess(np.broadcast_to(pts[:, None, :], (len(pts), n_legs, 3)))[
                :, leg
            ]
            <= -INSIDE_WALL_M
        )
        # A refused spot says the ground is likely missing around it too: candidates clear of
        # every refused spot by hole_clearance come first, then those merely not on one.
        clearance = self._config.hole_clearance
        near = np.full(len(pts), np.inf)
        for bad in refused:
            near = np.minimum(near, np.hypot(*(pts[:, :2] - bad[:2]).T))
        clear = ok & (near > clearance)
        close = ok & ~clear & (near > REFUSED_EXCLUSION_SHARE * clearance)
        return np.concatenate([pts[clear], pts[close]])

    def reachable(self, leg: int, point: Array) -> bool:
        """Whether ``point`` is a foothold inside the leg's workspace."""
        centre = self._ws.centre[leg]
        return bool(np.hypot(*(point[:2] - centre[:2])) <= self._ws.radius[leg] - INSIDE_WALL_M)

    def refuse(self, leg: int, swing: Swing) -> None:
        """No ground under the foot: remember the spot and try the next foothold."""
        self.retries += 1
        swing.retries += 1
        swing.refused.append(swing.foot.copy())
        if len(swing.candidates):
            swing.candidates = self.candidates(leg, swing.intended, swing.refused)
            if not len(swing.candidates) and not self.reachable(leg, swing.liftoff):
                # The body moved on and the lift-off point is out of reach: search anew.
                swing.refused = [swing.foot.copy()]
                swing.candidates = self.candidates(leg, swing.intended, swing.refused)
        else:
            # Even the lift-off point was refused (the ground changed): start the search anew.
            swing.refused = [swing.foot.copy()]
            swing.candidates = self.candidates(leg, swing.intended, [])
        # Out of a hole, the foot need only clear the surrounding ground, which is at about
        # the reference height, before it moves to the next candidate.
        swing.apex_z = min(
            max(swing.liftoff[2], self._refs[leg, 2]) + RETRY_LIFT_SHARE * self._config.step_height,
            self._top_z[leg],
        )
        swing.restart(retry=True)
