"""Physical parameters of the generated MuJoCo model.

The reasons for the defaults are in :mod:`freegait.sim.mujoco_robot` (servos, feet) and
:mod:`freegait.sim.mujoco_model` (contacts).
"""

from __future__ import annotations

from dataclasses import dataclass

from freegait import validation


@dataclass(frozen=True)
class PhysicsParams:
    """Physical parameters of the generated model (the module docstring says where the reasons are).

    Attributes:
        kp: servo stiffness [N m/rad].
        dampratio: servo damping ratio (1 = critical, from the joint inertia at q = 0).
        torque_limit: servo torque limit [N m].
        armature: reflected rotor inertia per joint [kg m^2].
        joint_damping: viscous joint damping [N m s/rad].
        friction: sliding friction coefficient of feet and ground.
        foot_radius: radius [m] of the foot sphere (centred on the FK foot point).
        solref: contact ``(timeconst [s], dampratio)``.
        solimp: contact impedance ``(dmin, dmax, width [m])``.
        impratio: ratio of frictional to normal constraint impedance (elliptic cones).
        touch_cone: half-angle [rad] of the cone about the body's -z axis within which a
            contact on the foot sphere is felt by the foot's touch sensor (the sole; about
            40 deg by default): a foot resting on the rim of a pit or pushed against its wall
            feels nothing (:mod:`freegait.sim.mujoco_robot`, "Foot sensing").
    """

    kp: float = 40.0
    dampratio: float = 1.0
    torque_limit: float = 3.0
    armature: float = 0.002
    joint_damping: float = 0.05
    friction: float = 1.0
    foot_radius: float = 0.01
    solref: tuple[float, float] = (0.005, 1.0)
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)
    impratio: float = 10.0
    touch_cone: float = 0.7

    def __post_init__(self) -> None:
        for name in ("kp", "dampratio", "torque_limit", "friction", "foot_radius", "impratio"):
            validation.real(getattr(self, name), f"sim.{name}", lo=0.0, lo_open=True)
        for name in ("armature", "joint_damping"):
            validation.real(getattr(self, name), f"sim.{name}", lo=0.0)
        validation.real(self.touch_cone, "sim.touch_cone", lo=0.05, hi=1.5, unit="rad")
