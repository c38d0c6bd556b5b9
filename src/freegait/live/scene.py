"""A MuJoCo model posed from any simulator's ground truth, for viewers and renderers.

The kinematic simulator has no MuJoCo model of its own; :class:`PosedModel` compiles one
(robot and terrain, as :class:`~freegait.sim.mujoco_sim.MujocoSimulator` would) and sets
its free joint and leg joints from a :class:`~freegait.interface.GroundTruth`: the body
pose, and the joint angles from inverse kinematics of the feet, lifted by the foot radius
(:attr:`PosedModel.lift`) so that the foot spheres rest on the ground where the kinematic
feet touch it. Nothing is simulated in it.
"""

from __future__ import annotations

from collections.abc import Sequence

import mujoco
import numpy as np
from numpy.typing import NDArray

from freegait.geometry import invert_transform, transform_points
from freegait.interface import GroundTruth
from freegait.robot.model import RobotModel
from freegait.sim.mujoco_model import PhysicsParams, build_model

Array = NDArray[np.float64]


class PosedModel:
    """The robot on its terrain in MuJoCo, posed from a ground truth.

    Attributes:
        model, data: the compiled model and its state (positions only).
        robot, terrain, params: as given (``params`` the default physics parameters).
    """

    def __init__(self, robot: RobotModel, terrain: object,
                 region: Sequence[float] = (-3.0, 3.0, -3.0, 3.0),
                 lift: float | None = None) -> None:
        self.robot, self.terrain = robot, terrain
        self.params = PhysicsParams()
        self.model = build_model(robot, terrain, region=region, params=self.params)
        self.data = mujoco.MjData(self.model)
        # MuJoCo's ground truth already has the feet at the sphere centres: lift = 0 there.
        self.lift = float(self.params.foot_radius if lift is None else lift)
        m = self.model
        self._root = int(m.jnt_qposadr[m.joint("root").id])
        self._joints = np.array([m.jnt_qposadr[m.joint(f"{n}_q{k + 1}").id]
                                 for n in robot.leg_names for k in range(3)])
        self._foot_sites = np.array([m.site(f"{n}_foot").id for n in robot.leg_names])

    def pose(self, truth: GroundTruth) -> None:
        """Set the model to ``truth``: body pose and the joints that put the feet there."""
        pose = truth.body_to_world
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, np.ascontiguousarray(pose[:3, :3]).ravel())
        self.data.qpos[self._root:self._root + 7] = np.r_[pose[:3, 3] + [0, 0, self.lift], quat]
        feet_in_body = transform_points(invert_transform(pose), truth.feet_in_world)
        q, _ = self.robot.ik(feet_in_body)
        self.data.qpos[self._joints] = q.ravel()
        mujoco.mj_forward(self.model, self.data)
