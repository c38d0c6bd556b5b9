"""Walk to three goals 1 m apart over rough ground with ``freegait/Walk-v0``, no learning.

The feedback law on the twist: walk straight at the goal (the robot is omnidirectional, so
``(vx, vy)`` points at it in the body frame), slowing down inside ``SLOW_RADIUS``, while
turning to face it (``wz`` proportional to the bearing). Run::

    python examples/goal_seeking.py              # kinematic and MuJoCo
    python examples/goal_seeking.py --sim kinematic

It prints, per simulator, the goals reached, the falls and the time taken, and exits 1
unless every goal was reached without a fall.
"""

from __future__ import annotations

import argparse
import math
import sys

import gymnasium as gym
import numpy as np

import freegait.envs  # noqa: F401  (registers freegait/Walk-v0)

#: Goals [m] in the world: each 1 m from the one before (the first 1 m from the start).
GOALS = ((1.0, 0.0), (1.0, 1.0), (0.0, 1.0))
TERRAIN = {"kind": "rough", "amplitude": 0.03, "wavelength": 0.4, "seed": 7}
#: Distance [m] inside which the robot slows down towards the goal.
SLOW_RADIUS = 0.3
#: Yaw-rate gain [1/s] on the bearing to the goal [rad].
TURN_GAIN = 1.5


def feedback(goal_in_body: np.ndarray, high: np.ndarray) -> np.ndarray:
    """The twist ``(vx, vy, wz)`` that walks to ``goal_in_body`` [m] within the limits."""
    gx, gy = float(goal_in_body[0]), float(goal_in_body[1])
    distance, bearing = math.hypot(gx, gy), math.atan2(gy, gx)
    speed = high[0] * min(1.0, max(0.2, distance / SLOW_RADIUS))
    wz = float(np.clip(TURN_GAIN * bearing, -high[2], high[2]))
    return np.array([speed * math.cos(bearing), speed * math.sin(bearing), wz], dtype=np.float32)


def drive(sim: str, seed: int = 0) -> dict:
    """Run one episode on ``sim``; returns goals reached, falls and simulated time."""
    env = gym.make("freegait/Walk-v0", sim=sim, terrain=TERRAIN, goals=GOALS,
                   goal_tolerance=0.1, max_time=60.0, controller={"speed": 0.3})
    obs, info = env.reset(seed=seed)
    high = env.action_space.high
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(feedback(obs[-2:], high))
    env.close()
    return {"sim": sim, "goals_reached": info["goals_reached"], "falls": int(info["fallen"]),
            "time_s": info["time"], "end_xy": [round(float(v), 3) for v in info["body_xyz"][:2]]}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sim", choices=("kinematic", "mujoco", "both"), default="both")
    args = parser.parse_args()
    sims = ("kinematic", "mujoco") if args.sim == "both" else (args.sim,)
    ok = True
    for sim in sims:
        r = drive(sim)
        print(f"{sim}: reached {r['goals_reached']} of {len(GOALS)} goals in {r['time_s']:.1f} s "
              f"simulated, falls {r['falls']}, ends at {r['end_xy']}")
        ok = ok and r["goals_reached"] == len(GOALS) and r["falls"] == 0
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
