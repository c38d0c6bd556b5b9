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
    crab = 0.0                 # [rad]
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from freegait.command import CommandSchedule, DrivingCommand
from freegait.controller.config import ControllerConfig
from freegait.errors import ScenarioError
from freegait.robot.loader import resolve_robot
from freegait.robot.model import RobotModel
from freegait.robot.stance import OVERRIDES as STANCE_OVERRIDES

Array = NDArray[np.float64]

SIM_KINDS = ("kinematic", "mujoco")
INITIAL_MODES = ("reference", "random")
#: Share of the workspace radius within which "random" initial feet are drawn.
RANDOM_FEET_RADIUS_FRACTION = 0.9
#: MuJoCo time step [s] when `[mujoco] physics_dt` is not given (the simulator's default).
DEFAULT_PHYSICS_DT = 0.002

_TOP_KEYS = (
    "duration", "sim", "seed", "control_dt", "robot", "terrain", "controller", "mujoco",
    "initial", "commands",
)
_ROBOT_KEYS = ("model", *STANCE_OVERRIDES)
_INITIAL_KEYS = ("feet", "seed")
_COMMAND_KEYS = ("t", "radius", "crab", "vx", "vy", "wz", "max_speed", "max_yaw_rate", "stop")
_TWIST_KEYS = ("vx", "vy", "wz")
_ARC_KEYS = ("radius", "crab")
_CAP_KEYS = ("max_speed", "max_yaw_rate")


# ---- small validators ---------------------------------------------------------------------
def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _number(
    value: Any,
    field: str,
    *,
    finite: bool = True,
    positive: bool = False,
    non_negative: bool = False,
) -> float:
    if not _is_number(value) or math.isnan(value):
        raise ScenarioError(field, f"must be a number, got {value!r}")
    if finite and not math.isfinite(value):
        raise ScenarioError(field, f"must be finite, got {value!r}")
    if positive and not value > 0:
        raise ScenarioError(field, f"must be > 0, got {value!r}")
    if non_negative and value < 0:
        raise ScenarioError(field, f"must be >= 0, got {value!r}")
    return float(value)


def _seed(value: Any, field: str) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < 0:
        raise ScenarioError(field, f"must be an integer >= 0, got {value!r}")
    return value


def _table(value: Any, field: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise ScenarioError(field, f"must be a table, got {value!r}")
    return value


def _check_keys(table: Mapping[str, Any], allowed: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in allowed:
            name = f"{where}.{key}" if where else key
            raise ScenarioError(name, f"unknown field; allowed: {', '.join(allowed)}")


def _reject_nan(value: Any, where: str) -> None:
    """NaN is never a valid value; catch it everywhere so no table can smuggle one in."""
    if isinstance(value, float) and math.isnan(value):
        raise ScenarioError(where or "scenario", "NaN is not allowed")
    if isinstance(value, Mapping):
        for key, item in value.items():
            _reject_nan(item, f"{where}.{key}" if where else str(key))
    elif isinstance(value, list):
        for i, item in enumerate(value):
            _reject_nan(item, f"{where}[{i}]")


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
        mujoco: options passed to the MuJoCo simulator.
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
    mujoco: Mapping[str, Any] = field(default_factory=dict)
    initial: str | tuple[tuple[float, float, float], ...] = "reference"
    initial_seed: int = 0
    source: str = ""
    source_path: str | None = None

    def __post_init__(self) -> None:
        _number(self.duration, "duration", positive=True)
        _number(self.control_dt, "control_dt", positive=True)
        if self.control_dt > self.duration:
            raise ScenarioError(
                "control_dt", f"must not exceed duration ({self.duration} s), got {self.control_dt}"
            )
        if self.sim not in SIM_KINDS:
            raise ScenarioError("sim", f"must be one of {', '.join(SIM_KINDS)}, got {self.sim!r}")
        _seed(self.seed, "seed")
        _seed(self.initial_seed, "initial.seed")
        if isinstance(self.initial, str) and self.initial not in INITIAL_MODES:
            raise ScenarioError(
                "initial.feet",
                f"must be one of {', '.join(INITIAL_MODES)} or a list of [x, y, z], "
                f"got {self.initial!r}",
            )
        if not isinstance(self.schedule, CommandSchedule):
            raise ScenarioError("commands", "must be a CommandSchedule")
        if not isinstance(self.controller, ControllerConfig):
            raise ScenarioError("controller", "must be a ControllerConfig")

    @property
    def n_ticks(self) -> int:
        """Number of control ticks: ``duration / control_dt`` rounded to the nearest integer."""
        return max(1, round(self.duration / self.control_dt))

    def build_robot(self) -> RobotModel:
        """The robot model (built-in or loaded from its file)."""
        return resolve_robot(self.robot_model, self.base_dir, self.robot_overrides)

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

    def _check_mujoco(self) -> None:
        """What can be checked of ``[mujoco]`` before building the model."""
        physics_dt = self.mujoco.get("physics_dt", DEFAULT_PHYSICS_DT)
        if not _is_number(physics_dt) or not physics_dt > 0:
            raise ScenarioError("mujoco.physics_dt", f"must be a number > 0 s, got {physics_dt!r}")
        ratio = self.control_dt / physics_dt
        if round(ratio) < 1 or abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio):
            raise ScenarioError(
                "control_dt",
                f"must be a whole multiple of mujoco.physics_dt = {physics_dt:g} s, "
                f"got {self.control_dt:g} s",
            )
        try:
            from freegait.sim.mujoco_sim import MujocoSimulator
        except ImportError:
            return  # checked again, with a clear error, when the episode starts
        import inspect

        params = inspect.signature(MujocoSimulator).parameters
        # "params" takes a PhysicsParams object, which TOML cannot express.
        allowed = tuple(
            p for p in params if p not in ("robot", "terrain", "control_dt", "params")
        )
        for key in self.mujoco:
            if key not in allowed:
                raise ScenarioError(
                    f"mujoco.{key}", f"unknown option; allowed: {', '.join(allowed)}"
                )

    def validate(self) -> None:
        """Check what needs the robot and the terrain built (all the file can get wrong)."""
        if self.sim == "mujoco":
            self._check_mujoco()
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
def _parse_command(i: int, raw: Any) -> tuple[float, DrivingCommand]:
    where = f"commands[{i}]"
    cmd = _table(raw, where)
    _check_keys(cmd, _COMMAND_KEYS, where)
    if "t" not in cmd:
        raise ScenarioError(f"{where}.t", "missing; every command needs its start time t [s]")
    t = _number(cmd["t"], f"{where}.t", non_negative=True)
    arc = [k for k in _ARC_KEYS if k in cmd]
    twist = [k for k in _TWIST_KEYS if k in cmd]
    caps = [k for k in _CAP_KEYS if k in cmd]
    stop = cmd.get("stop", False)
    if not isinstance(stop, bool):
        raise ScenarioError(f"{where}.stop", f"must be true or false, got {stop!r}")
    if stop:
        given = arc + twist + caps
        if given:
            raise ScenarioError(
                f"{where}.{given[0]}", "contradicts stop = true; a stop takes no other fields"
            )
        return t, DrivingCommand.stop()
    if arc and twist:
        raise ScenarioError(
            f"{where}.{arc[0]}",
            f"contradicts {where}.{twist[0]}; give either radius and crab, or vx, vy and wz",
        )
    if twist:
        if caps:
            raise ScenarioError(
                f"{where}.{caps[0]}",
                "not allowed with vx, vy, wz: the twist's magnitude already caps the speed",
            )
        vx, vy, wz = (_number(cmd.get(k, 0.0), f"{where}.{k}") for k in _TWIST_KEYS)
        return t, DrivingCommand.from_twist(vx, vy, wz)
    if not arc:
        raise ScenarioError(
            where, "needs radius (and crab), or vx, vy, wz, or stop = true; none given"
        )
    radius = _number(cmd.get("radius", math.inf), f"{where}.radius", finite=False)
    crab = _number(cmd.get("crab", 0.0), f"{where}.crab")
    max_speed = _number(cmd.get("max_speed", math.inf), f"{where}.max_speed",
                        finite=False, non_negative=True)
    max_yaw = _number(cmd.get("max_yaw_rate", math.inf), f"{where}.max_yaw_rate",
                      finite=False, non_negative=True)
    return t, DrivingCommand(radius=radius, crab=crab, max_speed=max_speed, max_yaw_rate=max_yaw)


def _parse_schedule(raw: Any) -> CommandSchedule:
    if raw is None:
        raise ScenarioError("commands", "missing; give at least one [[commands]] table with t = 0")
    if not isinstance(raw, list) or not raw:
        raise ScenarioError("commands", "must be one or more [[commands]] tables")
    pairs = [_parse_command(i, c) for i, c in enumerate(raw)]
    if pairs[0][0] != 0.0:
        raise ScenarioError(
            "commands[0].t", f"the first command must start at t = 0, got {pairs[0][0]}"
        )
    for i in range(1, len(pairs)):
        if not pairs[i][0] > pairs[i - 1][0]:
            raise ScenarioError(
                f"commands[{i}].t",
                f"times must increase; got {pairs[i - 1][0]} then {pairs[i][0]}",
            )
    return CommandSchedule.from_pairs(pairs)


def _parse_initial(raw: Mapping[str, Any]) -> str | tuple[tuple[float, float, float], ...]:
    feet = raw.get("feet", "reference")
    if isinstance(feet, str):
        if feet not in INITIAL_MODES:
            raise ScenarioError(
                "initial.feet",
                f"must be one of {', '.join(INITIAL_MODES)} or a list of [x, y, z], got {feet!r}",
            )
        return feet
    if not isinstance(feet, list) or not feet:
        raise ScenarioError(
            "initial.feet", f"must be one of {', '.join(INITIAL_MODES)} or a list of [x, y, z]"
        )
    out = []
    for i, point in enumerate(feet):
        if not isinstance(point, list) or len(point) != 3:
            raise ScenarioError(f"initial.feet[{i}]", f"must be [x, y, z] in m, got {point!r}")
        x, y, z = (_number(v, f"initial.feet[{i}][{k}]") for k, v in enumerate(point))
        out.append((x, y, z))
    return tuple(out)


def _parse_terrain(raw: Mapping[str, Any], seed: int) -> tuple[str, dict[str, Any]]:
    from freegait.terrain import TERRAIN_KINDS, terrain_parameters

    kind = raw.get("kind", "flat")
    if kind not in TERRAIN_KINDS:
        raise ScenarioError(
            "terrain.kind", f"unknown kind {kind!r}; allowed: {', '.join(TERRAIN_KINDS)}"
        )
    params = {k: v for k, v in raw.items() if k != "kind"}
    allowed = terrain_parameters(kind)
    _check_keys(params, ("kind", *allowed), "terrain")
    if "seed" in allowed and "seed" not in params:
        params["seed"] = seed
    return kind, params


def _parse_mujoco(raw: Mapping[str, Any]) -> dict[str, Any]:
    # The simulator validates names and ranges; here only the value types.
    for key, value in raw.items():
        scalar = isinstance(value, bool) or _is_number(value)
        numbers = isinstance(value, list) and all(_is_number(v) for v in value)
        if not (scalar or numbers):
            raise ScenarioError(
                f"mujoco.{key}", f"must be a number, a boolean or a list of numbers, got {value!r}"
            )
    return dict(raw)


def scenario_from_dict(
    data: Mapping[str, Any], source: str = "", source_path: str | Path | None = None
) -> Scenario:
    """Build and fully validate a :class:`Scenario` from parsed TOML."""
    _reject_nan(data, "")
    _check_keys(data, _TOP_KEYS, "")
    duration = _number(data.get("duration", 20.0), "duration", positive=True)
    sim = data.get("sim", "kinematic")
    if sim not in SIM_KINDS:
        raise ScenarioError("sim", f"must be one of {', '.join(SIM_KINDS)}, got {sim!r}")
    seed = _seed(data.get("seed", 0), "seed")
    control_dt = _number(data.get("control_dt", 0.01), "control_dt", positive=True)

    robot = _table(data.get("robot", {}), "robot")
    _check_keys(robot, _ROBOT_KEYS, "robot")
    model = robot.get("model", "hexapod")
    if not isinstance(model, str) or not model:
        raise ScenarioError("robot.model", f"must be a built-in name or a path, got {model!r}")

    kind, terrain_params = _parse_terrain(_table(data.get("terrain", {}), "terrain"), seed)

    ctrl = _table(data.get("controller", {}), "controller")
    _check_keys(ctrl, ControllerConfig.field_names(), "controller")
    controller = ControllerConfig(**ctrl)

    mujoco = _parse_mujoco(_table(data.get("mujoco", {}), "mujoco"))

    initial_table = _table(data.get("initial", {}), "initial")
    _check_keys(initial_table, _INITIAL_KEYS, "initial")
    initial = _parse_initial(initial_table)
    initial_seed = _seed(initial_table.get("seed", seed), "initial.seed")

    schedule = _parse_schedule(data.get("commands"))
    path = Path(source_path) if source_path is not None else None
    scenario = Scenario(
        schedule=schedule,
        duration=duration,
        sim=sim,
        seed=seed,
        control_dt=control_dt,
        robot_model=model,
        robot_overrides={k: v for k, v in robot.items() if k != "model"},
        base_dir=str(path.parent) if path is not None else None,
        terrain_kind=kind,
        terrain_params=terrain_params,
        controller=controller,
        mujoco=mujoco,
        initial=initial,
        initial_seed=initial_seed,
        source=source,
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
    path: Path | None = None
    if isinstance(path_or_text, Path) or ("\n" not in path_or_text and "=" not in path_or_text):
        path = Path(path_or_text)
        try:
            text = path.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise ScenarioError("scenario", f"no such file: {path}") from None
        except IsADirectoryError:
            raise ScenarioError("scenario", f"is a directory, not a TOML file: {path}") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise ScenarioError("scenario", f"cannot read {path}: {exc}") from None
    else:
        text = path_or_text
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        where = f" in {path}" if path is not None else ""
        raise ScenarioError("scenario", f"invalid TOML{where}: {exc}") from None
    return scenario_from_dict(data, source=text, source_path=path)


def demo_scenario_text() -> str:
    """The TOML text of the built-in demo scenario."""
    return resources.files("freegait").joinpath("data/demo.toml").read_text(encoding="utf-8")


def demo_scenario() -> Scenario:
    """The built-in demo: random stance, rough ground with forbidden cells, mixed commands."""
    return load_scenario(demo_scenario_text())
