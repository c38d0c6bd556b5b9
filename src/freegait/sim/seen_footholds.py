"""Perfect perception from a simulator: footholds judged on its own terrain.

A measuring instrument, not a sensor a robot has: it tells how far the blind controller is
from one that sees every hole (docs/mujoco.md, "Footholds seen"). A body-frame point is
accepted when the ground under it, and at eight points around it ``edge_margin`` away, can
bear a foot: a sphere foot whose centre lands closer than its radius to a hole's edge
touches the rim and can slide in.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from freegait.errors import ConfigError
from freegait.interface import Simulator, Terrain

if TYPE_CHECKING:
    from freegait.episode import EpisodeStepper

Array = NDArray[np.float64]

#: Points around each candidate, on a circle of radius ``edge_margin``.
RIM_POINTS = 8


class GroundTruthFootholds:
    """A foothold classifier (controller/perception.py) that reads the simulator's truth.

    Args:
        sim: where the body is, read at every call.
        terrain: the simulated ground.
        edge_margin: least distance [m] from a hole's edge, >= 0.
    """

    def __init__(self, sim: Simulator, terrain: Terrain, edge_margin: float) -> None:
        if not (isinstance(edge_margin, (int, float)) and math.isfinite(edge_margin)
                and edge_margin >= 0.0):
            raise ConfigError("edge_margin", f"must be a number >= 0 m, got {edge_margin!r}")
        self._sim = sim
        self._terrain = terrain
        angles = np.arange(RIM_POINTS) * 2.0 * np.pi / RIM_POINTS
        ring = float(edge_margin) * np.stack([np.cos(angles), np.sin(angles)], axis=1)
        centre = np.zeros((1, 2))
        self._offsets = np.concatenate([centre, ring]) if edge_margin else centre

    def __call__(self, points_in_body: Array) -> NDArray[np.bool_]:
        """Which of ``points_in_body`` (k, 3) [m] land on ground that bears, clear of edges."""
        pose = self._sim.body_to_world()
        world = np.asarray(points_in_body, dtype=float)[:, :3] @ pose[:3, :3].T + pose[:3, 3]
        x = world[:, None, 0] + self._offsets[None, :, 0]
        y = world[:, None, 1] + self._offsets[None, :, 1]
        solid = np.asarray(self._terrain.solid(x, y), dtype=bool)
        accepted: NDArray[np.bool_] = solid.all(axis=1)
        return accepted


def seeing(edge_margin: float | None) -> Callable[[EpisodeStepper], None] | None:
    """A ``setup`` for :func:`freegait.run.run_episode` that lends the episode's controller
    :class:`GroundTruthFootholds` with ``edge_margin`` [m]; ``None``: stay blind."""
    if edge_margin is None:
        return None
    margin = float(edge_margin)

    def setup(episode: EpisodeStepper) -> None:
        episode.controller.use_foothold_classifier(
            GroundTruthFootholds(episode.sim, episode.terrain, margin)
        )

    return setup
