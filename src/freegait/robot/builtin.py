"""Built-in robots: ``hexapod`` (default), ``octopod`` and ``quadruped``.

All are built by :func:`ring_robot`: legs evenly spaced along the two sides of a box body,
front legs splayed forward and rear legs backward, references straight out along each
leg's rest direction at the standing height.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

from freegait.errors import ConfigError
from freegait.robot.leg import LegGeometry
from freegait.robot.model import LegSpec, RobotModel


def ring_robot(
    name: str,
    mount_x: Sequence[float],
    yaw_left: Sequence[float],
    *,
    body_length: float,
    body_width: float,
    body_height: float = 0.05,
    body_mass: float = 1.5,
    reach: float = 0.15,
    standing_height: float = 0.10,
    coxa: float = 0.05,
    femur: float = 0.10,
    tibia: float = 0.14,
    workspace_radius: float = 0.06,
    workspace_below: float = 0.05,
    workspace_above: float = 0.05,
) -> RobotModel:
    """A robot with ``len(mount_x)`` legs on each side, ordered as a ring.

    Args:
        mount_x: x [m] of the mounts on one side, front to back.
        yaw_left: rest direction [rad] of each left leg, front to back (right legs mirror).
        reach: horizontal distance [m] from mount to reference foot.
        standing_height: height [m] of the mounts over the reference feet.
    """
    left: list[LegSpec] = []
    right: list[LegSpec] = []
    for k, (x, yaw) in enumerate(zip(mount_x, yaw_left, strict=True), start=1):
        for side, sign, out in (("L", 1.0, left), ("R", -1.0, right)):
            geom = LegGeometry(
                name=f"{side}{k}",
                mount_in_body=(x, sign * body_width / 2, 0.0),
                mount_yaw=sign * yaw,
                coxa=coxa,
                femur=femur,
                tibia=tibia,
            )
            ref = (
                x + reach * math.cos(sign * yaw),
                sign * body_width / 2 + reach * math.sin(sign * yaw),
                -standing_height,
            )
            out.append(LegSpec(geom, ref, workspace_radius, workspace_below, workspace_above))
    ring = tuple(left) + tuple(reversed(right))
    return RobotModel(
        name=name,
        legs=ring,
        body_length=body_length,
        body_width=body_width,
        body_height=body_height,
        body_mass=body_mass,
    )


def hexapod() -> RobotModel:
    """A 2.3 kg hexapod, 0.30 x 0.16 m body, legs L1 L2 L3 R3 R2 R1."""
    return ring_robot(
        "hexapod",
        mount_x=(0.12, 0.0, -0.12),
        yaw_left=(math.radians(45), math.radians(90), math.radians(135)),
        body_length=0.30,
        body_width=0.16,
    )


def octopod() -> RobotModel:
    """An eight-legged robot with a 0.42 m body."""
    return ring_robot(
        "octopod",
        mount_x=(0.18, 0.06, -0.06, -0.18),
        yaw_left=(math.radians(50), math.radians(80), math.radians(100), math.radians(130)),
        body_length=0.42,
        body_width=0.16,
        body_mass=2.0,
        workspace_radius=0.05,
    )


def quadruped() -> RobotModel:
    """A four-legged robot with legs at the body's corners, splayed out for a wide stance."""
    return ring_robot(
        "quadruped",
        mount_x=(0.14, -0.14),
        yaw_left=(math.radians(45), math.radians(135)),
        body_length=0.32,
        body_width=0.16,
        body_mass=1.2,
        reach=0.16,
        workspace_radius=0.065,
    )


BUILTIN_ROBOTS: dict[str, Callable[[], RobotModel]] = {
    "hexapod": hexapod,
    "octopod": octopod,
    "quadruped": quadruped,
}


#: Controller settings a built-in robot walks with unless the scenario's ``[controller]``
#: table sets them. The quadruped crawls one leg at a time, so its speed is one stroke per
#: four swings: at the default 0.4 s swing it cannot cover 0.3 m in 6 s (docs/mujoco.md,
#: "Random initial stances"); its short legs swing in 0.25 s. Each of its lifts leaves a
#: three-foot support whose margin only footholds can widen (the crawl), so it lifts at
#: 1.5 cm of margin rather than 2 cm: from random stances, with the greedy crawl, 384 of 400
#: kinematic runs and 92 of 100 MuJoCo runs walk on, against 336 and 75, with no fall either
#: way (the crawl's plan, controller/crawl_plan.py, brings them to 398 and 100).
CONTROLLER_DEFAULTS: dict[str, dict[str, float]] = {
    "quadruped": {"swing_time": 0.25, "stability_margin": 0.015},
}


def builtin_robot(name: str) -> RobotModel:
    """A built-in robot by name."""
    try:
        return BUILTIN_ROBOTS[name]()
    except KeyError:
        allowed = ", ".join(BUILTIN_ROBOTS)
        raise ConfigError(
            "robot.model",
            f"unknown robot {name!r}; built-in: {allowed}, or a path to a robot TOML file",
        ) from None
