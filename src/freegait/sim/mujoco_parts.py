"""Small :class:`mujoco.MjSpec` pieces shared by the robot, terrain and scenery builders."""

from __future__ import annotations

from collections.abc import Sequence

import mujoco

#: Side [px] of the built-in textures (sky gradient, ground checker).
TEXTURE_SIZE = 256
#: Torsional and rolling friction coefficients of every colliding geom.
SPIN_FRICTION, ROLL_FRICTION = 0.005, 0.0001
#: solimp's last two entries (width midpoint and power of its sigmoid): MuJoCo's defaults.
SOLIMP_SHAPE = (0.5, 2.0)


def builtin_texture(
    spec: mujoco.MjSpec,
    name: str,
    kind: mujoco.mjtTexture,
    builtin: mujoco.mjtBuiltin,
    rgb1: Sequence[float],
    rgb2: Sequence[float],
) -> mujoco.MjsTexture:
    """Add one of MuJoCo's procedural textures (gradient, checker) to ``spec``."""
    tex = spec.add_texture()
    tex.name = name
    tex.type = kind
    tex.builtin = builtin
    tex.width = tex.height = TEXTURE_SIZE
    tex.rgb1 = list(rgb1)
    tex.rgb2 = list(rgb2)
    return tex


def set_contact(
    geom: mujoco.MjsGeom,
    friction: float,
    solref: tuple[float, float],
    solimp: tuple[float, float, float],
) -> None:
    """Sliding ``friction`` and the soft-contact parameters of a colliding geom (condim 3)."""
    geom.friction = [friction, SPIN_FRICTION, ROLL_FRICTION]
    geom.solref = list(solref)
    geom.solimp = [*solimp, *SOLIMP_SHAPE]
    geom.condim = 3
