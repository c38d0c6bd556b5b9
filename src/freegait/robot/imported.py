"""The :class:`RobotModel` of a URDF or MJCF description: legs in ring order, stance chosen.

``load_description(path, overrides)`` reads the file (:mod:`freegait.robot.importer`), puts
the legs in ring order (:mod:`freegait.robot.ring`, saying so once on stderr), checks that
every leg reaches the ground and picks the reference stance and workspaces
(:mod:`freegait.robot.stance`), shrinking the workspace radius a little at a time if the
full reachability check of :class:`RobotModel` finds a point the coarse search missed.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import numpy as np

from freegait.errors import RobotModelError
from freegait.robot.importer import Imported, read_robot
from freegait.robot.model import LegSpec, RobotModel
from freegait.robot.ring import reorder_note, ring_order
from freegait.robot.stance import Stance, check_ground_reach, choose_stance

#: Tries, and the factor the workspace radius shrinks by each time, of the final check.
SHRINK_TRIES, SHRINK = 8, 0.9


def _model(imported: Imported, stance: Stance) -> RobotModel:
    legs = imported.legs
    refs = stance.references(legs)
    specs = tuple(
        LegSpec(leg, tuple(float(v) for v in refs[i]), stance.workspace_radius,  # type: ignore[arg-type]
                stance.workspace_below, stance.workspace_above)
        for i, leg in enumerate(legs)
    )
    body = imported.body
    size = np.maximum(np.array(body.box_hi) - np.array(body.box_lo), 1e-3)
    return RobotModel(
        name=imported.name,
        legs=specs,
        body_length=float(size[0]),
        body_width=float(size[1]),
        body_height=float(size[2]),
        body_mass=max(body.mass, 1e-6),
        body_com=body.com,
        source=imported.description,
        stance=stance,
    )


def robot_from_imported(imported: Imported,
                        overrides: Mapping[str, float] | None = None) -> RobotModel:
    """Ring order, stance and checks of an imported robot (module docstring)."""
    names = [leg.name for leg in imported.legs]
    mounts = np.array([leg.mount_in_body for leg in imported.legs])
    order = ring_order(names, mounts)
    note = reorder_note(imported.description.path.name, names, order)
    if note:
        print(f"freegait: {note}", file=sys.stderr)
    imported = replace(imported, legs=tuple(imported.legs[i] for i in order))
    underside = float(imported.body.box_lo[2])
    check_ground_reach(imported.legs, underside)
    stance = choose_stance(imported.legs, underside, overrides)
    fixed = "workspace_radius" in (overrides or {})
    for attempt in range(SHRINK_TRIES):
        try:
            return _model(imported, stance)
        except RobotModelError:
            if fixed or attempt == SHRINK_TRIES - 1:
                raise
            stance = replace(stance, workspace_radius=stance.workspace_radius * SHRINK)
    raise AssertionError("unreachable")


def load_description(path: str | Path, overrides: Mapping[str, float] | None = None,
                     *, quiet: bool = False) -> RobotModel:
    """A robot from a URDF (``.urdf``) or MJCF (``.xml``) file, stance chosen or overridden."""
    return robot_from_imported(read_robot(path, quiet=quiet), overrides)
