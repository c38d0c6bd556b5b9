"""Scenarios: one episode described in TOML, validated with errors that name the field.

The format (every field but ``commands`` optional; the full reference is in
``docs/scenarios.md``)::

    duration = 20.0            # simulated time [s]
    sim = "kinematic"          # kinematic | mujoco
    seed = 0                   # default seed of the terrain and of the initial stance
    control_dt = 0.01          # control period [s]
    [robot]
    model = "hexapod"          # a built-in name or a robot TOML file (relative to this file)
    [terrain]
    kind = "rough"             # flat | rough | forbidden_cells | stepping_stones | steps | slope
    amplitude = 0.03           # kind-specific fields
    [controller]               # any field of ControllerConfig
    speed = 0.3
    [mujoco]                   # options of the MuJoCo simulator (numbers, booleans, lists)
    physics_dt = 0.002
    [initial]
    feet = "random"            # reference | random | [[x, y, z], ...] in the body frame
    seed = 1
    [[commands]]               # each takes effect at time t [s]
    t = 0.0
    radius = inf               # [m]; or vx, vy [m/s], wz [rad/s]; or stop = true
    crab = 0.0                 # [rad] in [-2 pi, 2 pi]; or crab_deg [deg]
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from freegait import validation as v
from freegait.command import CommandSchedule, schedule_from_tables
from freegait.controller.config import ControllerConfig
from freegait.errors import ScenarioError
from freegait.robot.builtin import CONTROLLER_DEFAULTS
from freegait.robot.loader import resolve_robot
from freegait.robot.model import RobotModel
from freegait.robot.stance import OVERRIDES as STANCE_OVERRIDES
from freegait.sim.mujoco_options import MujocoOptions

Array = NDArray[np.float64]

SIM_KINDS = ("kinematic", "mujoco")
INITIAL_MODES = ("reference", "random")
#: Share of the workspace radius within which "random" initial feet are drawn.
RANDOM_FEET_RADIUS_FRACTION = 0.9

_TOP_KEYS = (
    "duration", "sim", "seed", "control_dt", "robot", "terrain", "controller", "mujoco",
    "initial", "commands",
)
_ROBOT_KEYS = ("model", *STANCE_OVERRIDES)
_INITIAL_KEYS = ("feet", "seed")
_E = ScenarioError


# ---- the scenario -------------------------------------------------------------------------
@dataclass(frozen=True)
class Scenario:
    """One episode: robot, terrain, controller, initial stance and commands.

    Attributes:
        schedule: the driving commands and the times [s] they take effect.
        duration: simulated time [s].
        sim: ``"kinematic"`` or ``"mujoco"``.
        seed: default seed of the terrain and of the random initial stance.
        control_dt: control period [s].
        robot_model: built-in robot name or robot file path (TOML, URDF or MJCF).
        robot_overrides: stance values of a URDF/MJCF robot fixed in ``[robot]``
            (``standing_height``, ``workspace_radius``, ...).
        base_dir: directory relative robot paths are resolved against (the scenario file's).
        terrain_kind: terrain kind, one of ``freegait.terrain.TERRAIN_KINDS``.
        terrain_params: the kind's parameters (``seed`` filled in from ``seed`` if the kind
            takes one and the file did not set it).
        controller: controller parameters.
        mujoco: the MuJoCo simulator's options (checked whatever ``sim`` is).
        initial: ``"reference"``, ``"random"`` or explicit feet ((n, 3) tuples [m], body frame).
        initial_seed: seed of the random initial stance.
        source: the scenario's TOML text (copied into outputs for reproducibility).
        source_path: the file it came from, if any.
    """

    schedule: CommandSchedule
    duration: float = 20.0
    sim: str = "kinematic"
    seed: int = 0
    control_dt: float = 0.01
    robot_model: str = "hexapod"
    robot_overrides: Mapping[str, float] = field(default_factory=dict)
    base_dir: str | None = None
    terrain_kind: str = "flat"
    terrain_params: Mapping[str, Any] = field(default_factory=dict)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    mujoco: MujocoOptions = field(default_factory=MujocoOptions)
    initial: str | tuple[tuple[float, float, float], ...] = "reference"
    initial_seed: int = 0
    source: str = ""
    source_path: str | None = None

    def __post_init__(self) -> None:
        v.real(self.duration, "duration", lo=0, lo_open=True, error=_E)
        v.real(self.control_dt, "control_dt", lo=0, lo_open=True, error=_E)
        if self.control_dt > self.duration:
            raise ScenarioError(
                "control_dt", f"must not exceed duration ({self.duration} s), got {self.control_dt}"
            )
        v.choice(self.sim, "sim", SIM_KINDS, error=_E)
        v.integer(self.seed, "seed", lo=0, error=_E)
        v.integer(self.initial_seed, "initial.seed", lo=0, error=_E)
        if isinstance(self.initial, str) and self.initial not in INITIAL_MODES:
            raise ScenarioError(
                "initial.feet",
                f"must be one of {', '.join(INITIAL_MODES)} or a list of [x, y, z], "
                f"got {self.initial!r}",
            )
        for name, kind in (("schedule", CommandSchedule), ("controller", ControllerConfig),
                           ("mujoco", MujocoOptions)):
            if not isinstance(getattr(self, name), kind):
                raise ScenarioError(name, f"must be a {kind.__name__}")

    @property
    def n_ticks(self) -> int:
        """Number of control ticks: ``duration / control_dt`` rounded to the nearest integer."""
        return max(1, round(self.duration / self.control_dt))

    def build_robot(self) -> RobotModel:
        """The robot model (built-in or loaded from its file)."""
        return resolve_robot(self.robot_model, self.base_dir, self.robot_overrides)

    def robot_file(self) -> Path | None:
        """The robot file the scenario names (resolved against ``base_dir``), or None for a
        built-in robot."""
        from freegait.robot import BUILTIN_ROBOTS

        if self.robot_model in BUILTIN_ROBOTS:
            return None
        path = Path(self.robot_model).expanduser()
        if not path.is_absolute() and self.base_dir is not None:
            path = Path(self.base_dir) / path
        return path

    def build_terrain(self) -> Any:
        """The terrain (a ``freegait.terrain.Terrain``)."""
        from freegait.terrain import make_terrain

        return make_terrain(self.terrain_kind, **dict(self.terrain_params))

    def initial_feet(self, robot: RobotModel) -> Array:
        """Initial foot positions (n, 3) [m] in the body frame.

        ``"reference"``: the reference positions. ``"random"``: each foot uniform in the disc
        of radius 0.9 x workspace radius around its reference (radius ``R sqrt(u)``), at the
        reference height, drawn from ``numpy.random.default_rng(initial_seed)`` as one
        (n, 2) array of ``(u, angle / 2 pi)``. Explicit feet are checked to lie inside their
        workspaces.
        """
        refs = robot.references_in_body.copy()
        n = robot.n_legs
        if isinstance(self.initial, str):
            if self.initial == "reference":
                return refs
            rng = np.random.default_rng(self.initial_seed)
            draws = rng.random((n, 2))
            radius = RANDOM_FEET_RADIUS_FRACTION * robot.workspaces.radius * np.sqrt(draws[:, 0])
            angle = 2.0 * np.pi * draws[:, 1]
            refs[:, 0] += radius * np.cos(angle)
            refs[:, 1] += radius * np.sin(angle)
            return refs
        feet = np.array(self.initial, dtype=float)
        if feet.shape != (n, 3):
            raise ScenarioError(
                "initial.feet",
                f"robot {robot.name} has {n} legs ({', '.join(robot.leg_names)}); "
                f"give {n} points [x, y, z], got {len(self.initial)}",
            )
        inside = robot.workspaces.contains(feet)
        excess = robot.workspaces.excess(feet)
        for i in range(n):
            if not inside[i]:
                raise ScenarioError(
                    f"initial.feet[{i}]",
                    f"leg {robot.leg_names[i]}: {list(feet[i])} is {excess[i]:.4f} m outside its "
                    f"workspace (a cylinder of radius {robot.workspaces.radius[i]:.3f} m about "
                    f"the reference {[round(v, 4) for v in refs[i]]}, from "
                    f"{robot.workspaces.z_below[i]:.3f} m below to "
                    f"{robot.workspaces.z_above[i]:.3f} m above it)",
                )
        return feet

    def validate(self) -> None:
        """Check what needs the robot and the terrain built (all the file can get wrong)."""
        if self.sim == "mujoco":
            self.mujoco.substeps(self.control_dt)
        robot = self.build_robot()
        terrain = self.build_terrain()
        feet = self.initial_feet(robot)
        # The robot starts at the origin facing +x: body-frame x, y are world x, y.
        ground = np.asarray(terrain.ground_height(feet[:, 0], feet[:, 1]), dtype=float)
        for i in np.flatnonzero(~np.isfinite(ground)):
            raise ScenarioError(
                f"initial.feet[{i}]",
                f"leg {robot.leg_names[i]}: stands over a hole of the terrain at "
                f"({feet[i, 0]:.3f}, {feet[i, 1]:.3f}) m; move it or enlarge "
                "terrain.start_clear_radius",
            )


# ---- parsing ------------------------------------------------------------------------------
def _parse_initial(f: v.Fields) -> str | tuple[tuple[float, float, float], ...]:
    feet = f.get("feet", "reference")
    modes = f"must be one of {', '.join(INITIAL_MODES)} or a list of [x, y, z]"
    if isinstance(feet, str):
        if feet not in INITIAL_MODES:
            raise ScenarioError("initial.feet", f"{modes}, got {feet!r}")
        return feet
    if not isinstance(feet, list) or not feet:
        raise ScenarioError("initial.feet", modes)
    points = (v.vector(p, f"initial.feet[{i}]", 3, unit="m", what="[x, y, z]", error=_E)
              for i, p in enumerate(feet))
    return tuple((x, y, z) for x, y, z in points)


def _parse_terrain(f: v.Fields, seed: int) -> tuple[str, dict[str, Any]]:
    from freegait.terrain import TERRAIN_KINDS, terrain_parameters

    kind = f.get("kind", "flat")
    if kind not in TERRAIN_KINDS:
        raise ScenarioError(
            "terrain.kind", f"unknown kind {kind!r}; allowed: {', '.join(TERRAIN_KINDS)}"
        )
    allowed = terrain_parameters(kind)
    v.check_keys(f.data, ("kind", *allowed), "terrain", error=_E)
    params = {k: val for k, val in f.data.items() if k != "kind"}
    if "seed" in allowed and "seed" not in params:
        params["seed"] = seed
    return kind, params


def _robot_model(f: v.Fields) -> str:
    model = f.get("model", "hexapod")
    if not isinstance(model, str) or not model:
        raise ScenarioError("robot.model", f"must be a built-in name or a path, got {model!r}")
    return model


def _toml_text(data: Mapping[str, Any]) -> str:
    """TOML text of parsed scenario data, so that a scenario built from a dict (a sweep's
    episode, a study) still writes a ``scenario.toml`` that runs again."""
    import tomlkit

    try:
        return tomlkit.dumps(dict(data))
    except (TypeError, ValueError):
        return ""


def scenario_from_dict(
    data: Mapping[str, Any], source: str = "", source_path: str | Path | None = None
) -> Scenario:
    """Build and fully validate a :class:`Scenario` from parsed TOML."""
    v.reject_nan(data, "", error=_E)
    top = v.Fields(data, "", _TOP_KEYS, error=_E)
    seed = top.integer("seed", 0, lo=0)
    initial = top.table("initial", _INITIAL_KEYS)
    path = Path(source_path) if source_path is not None else None
    kind, terrain_params = _parse_terrain(top.table("terrain"), seed)
    robot_model = _robot_model(top.table("robot", _ROBOT_KEYS))
    controller = {
        **CONTROLLER_DEFAULTS.get(robot_model, {}),
        **top.table("controller", ControllerConfig.field_names()).data,
    }
    scenario = Scenario(
        schedule=schedule_from_tables(data.get("commands")),
        duration=top.real("duration", 20.0, lo=0, lo_open=True),
        sim=top.choice("sim", SIM_KINDS, "kinematic"),
        seed=seed,
        control_dt=top.real("control_dt", 0.01, lo=0, lo_open=True),
        robot_model=robot_model,
        robot_overrides={k: x for k, x in top.get("robot", {}).items() if k != "model"},
        base_dir=str(path.parent) if path is not None else None,
        terrain_kind=kind,
        terrain_params=terrain_params,
        controller=ControllerConfig(**controller),
        mujoco=MujocoOptions.from_table(top.get("mujoco", {})),
        initial=_parse_initial(initial),
        initial_seed=initial.integer("seed", seed, lo=0),
        source=source or _toml_text(data),
        source_path=str(path) if path is not None else None,
    )
    scenario.validate()
    return scenario


def load_scenario(path_or_text: str | Path) -> Scenario:
    """Load and validate a scenario from a file path or from TOML text.

    A :class:`~pathlib.Path`, or a string without a newline or ``=``, is read as a file;
    any other string is parsed as TOML text (relative robot paths then resolve against the
    current directory).

    Raises:
        ScenarioError / ConfigError: naming the offending field and the allowed values.
    """
    text, data, path = v.load_toml_source(path_or_text, "scenario", error=_E)
    return scenario_from_dict(data, source=text, source_path=path)


def demo_scenario_text() -> str:
    """The TOML text of the built-in demo scenario."""
    return resources.files("freegait").joinpath("data/demo.toml").read_text(encoding="utf-8")


def demo_scenario() -> Scenario:
    """The built-in demo: random stance, rough ground with forbidden cells, mixed commands."""
    return load_scenario(demo_scenario_text())
