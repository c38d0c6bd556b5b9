"""The slow straight walk on flat ground shared by the touch-down tests."""

from __future__ import annotations

from freegait.log import EpisodeLog
from freegait.run import run_episode
from freegait.scenario import load_scenario


def slow_walk(sim: str, controller: str) -> EpisodeLog:
    """5 s straight on flat ground at 0.1 m/s in ``sim``, with the ``[controller]`` line
    ``controller`` (``name = value``) besides the speed: the episode's log."""
    text = (f'duration = 5.0\nsim = "{sim}"\n[terrain]\nkind = "flat"\n'
            "[mujoco]\nregion = [-1.0, 2.0, -1.0, 1.0]\n"
            f"[controller]\nspeed = 0.1\n{controller}\n"
            "[[commands]]\nt = 0.0\nradius = inf\n")
    return run_episode(load_scenario(text), progress=False).log
