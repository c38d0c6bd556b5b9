"""The ``[mujoco]`` options of a scenario: one frozen type, validated once.

Importing this module does not import MuJoCo, so a scenario is checked completely on a
machine without it.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from freegait import validation as v
from freegait.errors import ConfigError

#: Field path prefix of the options in errors (``mujoco.physics_dt``).
WHERE = "mujoco"
#: Relative slack of "control_dt is a whole multiple of physics_dt" (float division noise).
MULTIPLE_TOLERANCE = 1e-9


@dataclass(frozen=True)
class MujocoOptions:
    """Options of :class:`~freegait.sim.mujoco_sim.MujocoSimulator` (``[mujoco]`` table).

    Attributes:
        physics_dt: MuJoCo time step [s]; the control period must be a whole multiple of it.
        contact_threshold: touch-sensor normal force [N] above which a foot is in contact.
            0.5 N is ~ 1/8 of a foot's share of the weight of a 2.3 kg hexapod standing on
            six legs and ~ 1/15 on a tripod: above servo and impact chatter of a swing
            foot grazing the ground, well below a loaded foot.
        tilt_limit: body tilt [rad] (angle between body z and world z) beyond which the
            robot counts as fallen; 0.5 rad (29 deg) is far beyond any posture the controller
            commands on the built-in terrains (slopes up to ~ 15 deg).
        collapse_fraction: fallen when the body centre is lower than this fraction of the
            standing height above the terrain under it.
        settle_time: time [s] the robot holds its reset joints before time 0.
        workspace_tolerance: distance [m] a support foot may leave its workspace before it
            counts as a workspace violation (servo tracking error under load).
        region: ``(x_min, x_max, y_min, y_max)`` [m] covered by the heightfield; leaving it
            counts as fallen (there is no ground outside).
        hfield_resolution: heightfield spacing [m].
    """

    physics_dt: float = 0.002
    contact_threshold: float = 0.5
    tilt_limit: float = 0.5
    collapse_fraction: float = 0.5
    settle_time: float = 0.5
    workspace_tolerance: float = 0.005
    region: tuple[float, float, float, float] = (-3.0, 3.0, -3.0, 3.0)
    hfield_resolution: float = 0.01

    def __post_init__(self) -> None:
        def positive(name: str, unit: str) -> float:
            return v.real(getattr(self, name), v.join(WHERE, name), lo=0, lo_open=True, unit=unit)

        fixed = {
            "physics_dt": positive("physics_dt", "s"),
            "contact_threshold": positive("contact_threshold", "N"),
            "tilt_limit": positive("tilt_limit", "rad"),
            "collapse_fraction": positive("collapse_fraction", ""),
            "settle_time": v.real(self.settle_time, f"{WHERE}.settle_time", lo=0, unit="s"),
            "workspace_tolerance": v.real(self.workspace_tolerance,
                                          f"{WHERE}.workspace_tolerance", lo=0, unit="m"),
            "hfield_resolution": positive("hfield_resolution", "m"),
        }
        region = v.vector(self.region, f"{WHERE}.region", 4, unit="m")
        if not (region[0] < region[1] and region[2] < region[3]):
            raise ConfigError(f"{WHERE}.region",
                              f"must be [x_min, x_max, y_min, y_max] with min < max, got "
                              f"{list(self.region)!r}")
        for name, value in (*fixed.items(), ("region", region)):
            object.__setattr__(self, name, value)  # plain floats and tuples, whatever was given

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_table(cls, raw: object, where: str = WHERE) -> MujocoOptions:
        """The options of a parsed ``[mujoco]`` table (unknown names refused)."""
        table = v.Fields(raw, where, cls.field_names())
        return cls(**dict(table.data))

    def replace(self, **changes: Any) -> MujocoOptions:
        """A copy with some options changed (unknown names refused)."""
        v.check_keys(changes, self.field_names(), WHERE)
        return dataclasses.replace(self, **changes)

    def as_table(self) -> dict[str, Any]:
        """The options as a TOML-ready table (lists for tuples)."""
        out: dict[str, Any] = dataclasses.asdict(self)
        out["region"] = list(self.region)
        return out

    def substeps(self, control_dt: float, field: str = "control_dt") -> int:
        """MuJoCo steps per control period; ``control_dt`` [s] must be a whole multiple of
        ``physics_dt`` (else a ConfigError on ``field``)."""
        control_dt = v.real(control_dt, field, lo=0, lo_open=True, unit="s")
        ratio = control_dt / self.physics_dt
        n = round(ratio)
        if n < 1 or abs(ratio - n) > MULTIPLE_TOLERANCE * max(1.0, ratio):
            raise ConfigError(
                field,
                f"must be a whole multiple of {WHERE}.physics_dt = {self.physics_dt:g} s, "
                f"got {control_dt:g} s ({ratio:.6g} physics steps)",
            )
        return n


def options_of(raw: Mapping[str, Any] | MujocoOptions | None) -> MujocoOptions:
    """``raw`` as options: a table, options already, or None for the defaults."""
    if raw is None:
        return MujocoOptions()
    if isinstance(raw, MujocoOptions):
        return raw
    return MujocoOptions.from_table(raw)
