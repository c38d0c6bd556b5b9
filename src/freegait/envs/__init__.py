"""Gymnasium environments: importing this module registers ``freegait/Walk-v0``.

``gymnasium.make("freegait.envs:freegait/Walk-v0")`` imports it on the way.
"""

from __future__ import annotations

import os

if not os.environ.get("DISPLAY"):
    # Offscreen rendering (render_mode="rgb_array") needs EGL without a display; set before
    # MuJoCo loads, as the command line does.
    os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium

ENV_ID = "freegait/Walk-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="freegait.envs.walk:WalkEnv")

__all__ = ["ENV_ID"]
