"""Joint vectors for kinematics tests."""

from __future__ import annotations

import numpy as np


def random_joints(robot, count: int, seed: int) -> list[np.ndarray]:
    """``count`` joint vectors (n_legs, 3) [rad], each uniform within ``robot``'s limits."""
    arr = robot.leg_arrays
    rng = np.random.default_rng(seed)
    return [arr.q_min + rng.random(arr.q_min.shape) * (arr.q_max - arr.q_min)
            for _ in range(count)]
