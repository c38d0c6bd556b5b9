"""What ``freegait robot inspect`` shows of a robot: its legs, masses, stance, a top view."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from freegait.robot.chain import ChainLeg
from freegait.robot.model import RobotModel


def stance_record(robot: RobotModel) -> dict[str, Any]:
    """The robot's stance as plain numbers (for the inspection and a run's outputs) [m]."""
    ws = robot.workspaces
    record: dict[str, Any] = {
        "robot": robot.name,
        "legs": list(robot.leg_names),
        "standing_height": robot.standing_height,
        "references_in_body": robot.references_in_body.round(6).tolist(),
        "workspace_radius": ws.radius.round(6).tolist(),
        "workspace_below": ws.z_below.round(6).tolist(),
        "workspace_above": ws.z_above.round(6).tolist(),
        "chosen": robot.stance is not None,
    }
    if robot.stance is not None:
        record["reach"] = robot.stance.reach
    return record


def _deg(v: float) -> str:
    return f"{math.degrees(v):.0f}"


def _leg_lines(robot: RobotModel) -> list[str]:
    lines = []
    for spec in robot.legs:
        g = spec.geometry
        if isinstance(g, ChainLeg):
            lengths, joints, foot = g.link_lengths, ", ".join(g.joint_names), g.foot_source
        else:
            lengths, joints, foot = (g.coxa, g.femur, g.tibia), f"{g.name}_q1..q3", "built in"
        limits = " ".join(f"[{_deg(lo)}, {_deg(hi)}]" for lo, hi in zip(g.q_min, g.q_max,
                                                                          strict=True))
        mount = ", ".join(f"{v:.3f}" for v in g.mount_in_body)
        lines.append(f"  {g.name:<6} joints {joints}")
        lines.append(f"         mount ({mount}) m, links {lengths[0]:.3f} {lengths[1]:.3f} "
                     f"{lengths[2]:.3f} m, limits {limits} deg, mass {g.mass:.3f} kg")
        lines.append(f"         foot: {foot}")
    return lines


def inspect_text(robot: RobotModel) -> str:
    """The inspection report (module docstring), one item a line."""
    ws = robot.workspaces
    source = robot.source.path if robot.source is not None else "built in / TOML"
    lines = [
        f"robot {robot.name} ({source})",
        f"body: {robot.body_length:.3f} x {robot.body_width:.3f} x {robot.body_height:.3f} m, "
        f"mass {robot.body_mass:.3f} kg; total mass {robot.total_mass:.3f} kg",
        f"legs in ring order: {' '.join(robot.leg_names)}",
        *_leg_lines(robot),
        f"stance ({'chosen from reach and limits' if robot.stance else 'as stated'}): "
        f"standing height {robot.standing_height:.3f} m"
        + (f", reach {robot.stance.reach:.3f} m from each mount" if robot.stance else ""),
        f"workspaces: radius {ws.radius.min():.3f} m, below {ws.z_below.min():.3f} m, "
        f"above {ws.z_above.min():.3f} m",
        "reference feet [m, body frame]:",
    ]
    for name, ref in zip(robot.leg_names, robot.references_in_body, strict=True):
        lines.append(f"  {name:<6} ({ref[0]:.3f}, {ref[1]:.3f}, {ref[2]:.3f})")
    return "\n".join(lines) + "\n"


def draw_top_view(robot: RobotModel, path: str | Path) -> None:
    """A PNG of the robot from above: body outline, legs at the reference stance,
    workspace circles; written under a temporary name and renamed when complete."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Rectangle

    q, _ = robot.ik(robot.references_in_body)
    pts = robot.leg_arrays.joint_points(q)
    fig, ax = plt.subplots(figsize=(5.5, 5.5), dpi=120)
    length, width = robot.body_length, robot.body_width
    ax.add_patch(Rectangle((-length / 2, -width / 2), length, width, fill=False,
                               lw=1.5, color="0.3", label="body"))
    ws = robot.workspaces
    for i, name in enumerate(robot.leg_names):
        ax.plot(pts[i, :, 0], pts[i, :, 1], "-o", ms=3, lw=2, color="tab:blue")
        c = ws.centre[i]
        ax.add_patch(Circle((c[0], c[1]), ws.radius[i], fill=False, ls="--",
                                color="tab:green"))
        ax.annotate(f"{i + 1} {name}", (c[0], c[1]), ha="center", va="center", fontsize=8)
    ax.annotate("front", (length / 2, 0), xytext=(length / 2 + 0.03, 0),
                arrowprops={"arrowstyle": "<-"}, va="center", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m] (body frame)")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{robot.name}: legs at the reference stance, workspaces dashed", fontsize=9)
    span = float(np.max(np.abs(ws.centre[:, :2])) + 1.3 * ws.radius.max())
    ax.set_xlim(-span, span)
    ax.set_ylim(-span, span)
    ax.grid(alpha=0.3)
    p = Path(path)
    tmp = p.with_name(p.name + ".tmp.png")
    fig.savefig(tmp)
    plt.close(fig)
    tmp.replace(p)
