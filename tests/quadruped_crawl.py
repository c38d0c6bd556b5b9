"""Helpers shared by the crawl's tests: random stances, an independent triangle margin and a
short walk."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from freegait.robot.builtin import builtin_robot
from freegait.run import run_episode
from freegait.scenario import scenario_from_dict

QUAD = builtin_robot("quadruped")
CENTRES = QUAD.workspaces.centre[:, :2].tolist()
RADII = QUAD.workspaces.radius.tolist()


def random_feet(rng: np.random.Generator, share: float = 0.95) -> list[tuple[float, float]]:
    """Four quadruped feet inside their workspaces, anywhere up to ``share`` of the radius."""
    feet = []
    for (cx, cy), r in zip(CENTRES, RADII, strict=True):
        a, d = rng.uniform(0, 2 * math.pi), share * r * math.sqrt(rng.uniform())
        feet.append((cx + d * math.cos(a), cy + d * math.sin(a)))
    return feet


def triangle_margin(tri, x: float, y: float) -> float:
    """Margin of (x, y) in a triangle: the least distance to its edges, inward positive."""
    out = []
    for i in range(3):
        a, b, c = tri[i], tri[(i + 1) % 3], tri[(i + 2) % 3]
        ex, ey = b[0] - a[0], b[1] - a[1]
        n = (-ey / math.hypot(ex, ey), ex / math.hypot(ex, ey))
        if n[0] * (c[0] - a[0]) + n[1] * (c[1] - a[1]) < 0:
            n = (-n[0], -n[1])
        out.append(n[0] * (x - a[0]) + n[1] * (y - a[1]))
    return min(out)


def walk(seed: int, **controller: Any) -> dict[str, Any]:
    """Metrics of the quadruped walking straight ahead for 6 s from random stance ``seed``
    on flat ground (kinematic), with ``controller`` settings."""
    d = {"duration": 6.0, "sim": "kinematic", "seed": seed, "robot": {"model": "quadruped"},
         "terrain": {"kind": "flat"}, "initial": {"feet": "random"},
         "controller": controller, "commands": [{"t": 0.0, "radius": float("inf")}]}
    metrics: dict[str, Any] = run_episode(scenario_from_dict(d), progress=False).metrics
    return metrics
