"""Small URDF robots written for the importer's tests (a helper module, not a test)."""

from __future__ import annotations

import math


def _link(name: str, mass: float | None = None, box: tuple[float, float, float] | None = None
          ) -> str:
    inertial = ""
    if mass is not None and box is not None:
        a, b, c = (v * v for v in box)  # a uniform box's moments
        inertial = (f'<inertial><mass value="{mass}"/><inertia ixx="{mass * (b + c) / 12}" '
                    f'iyy="{mass * (a + c) / 12}" izz="{mass * (a + b) / 12}" ixy="0" '
                    'ixz="0" iyz="0"/></inertial>')
    geom = ""
    if box is not None:
        geom = (f'<collision><geometry><box size="{box[0]} {box[1]} {box[2]}"/></geometry>'
                "</collision>")
    return f'<link name="{name}">{inertial}{geom}</link>'


def _joint(name: str, kind: str, parent: str, child: str, xyz: str, rpy: str, axis: str,
           limits: tuple[float, float]) -> str:
    limit = "" if kind in ("continuous", "fixed") else (
        f'<limit lower="{limits[0]}" upper="{limits[1]}" effort="2" velocity="5"/>')
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/>'
            f'<child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/>'
            f'<axis xyz="{axis}"/>{limit}</joint>')


def hexapod_urdf(n_legs: int = 6, joints: tuple[str, ...] = ("revolute",) * 3,
                 bad_leg: int = 0, femur: float = 0.08, tibia: float = 0.12,
                 body_height: float = 0.04, order: list[int] | None = None) -> str:
    """A URDF robot with ``n_legs`` legs around a box body; leg ``bad_leg`` gets ``joints``
    (kinds of its joints, body to foot), the others three revolute joints."""
    parts = ['<?xml version="1.0"?>', '<robot name="testbot">',
             _link("body", 1.0, (0.24, 0.14, body_height))]
    axes = ("0 0 1", "0 1 0", "0 1 0")
    limits = ((-1.0, 1.0), (-1.2, 1.2), (0.0, 2.5))
    lengths = (0.04, femur, tibia)
    for i in order if order is not None else range(n_legs):
        angle = 2 * math.pi * (i + 0.5) / n_legs
        mount = f"{0.12 * math.cos(angle):.6f} {0.07 * math.sin(angle):.6f} 0"
        kinds = joints if i == bad_leg else ("revolute",) * 3
        parent = "body"
        for k, kind in enumerate(kinds):
            child = f"L{i + 1}_link{k + 1}"
            parts.append(_link(child, 0.03, (0.02, 0.02, 0.02)))
            xyz = mount if k == 0 else f"{lengths[min(k - 1, 2)]} 0 0"
            rpy = f"0 0 {angle:.6f}" if k == 0 else "0 0 0"
            parts.append(_joint(f"L{i + 1}_j{k + 1}", kind, parent, child, xyz, rpy,
                                axes[min(k, 2)], limits[min(k, 2)]))
            parent = child
        parts.append(_link(f"L{i + 1}_foot"))
        parts.append(_joint(f"L{i + 1}_foot_fixed", "fixed", parent, f"L{i + 1}_foot",
                            f"{lengths[min(len(kinds) - 1, 2)]} 0 0", "0 0 0", "1 0 0",
                            (0, 0)))
    parts.append("</robot>")
    return "\n".join(parts) + "\n"
