"""The output directory of one episode: metrics, log, plots and a self-contained scenario.

The ``scenario.toml`` written is the text that was parsed; when it names a robot file, that
file is copied beside it and the copy's name written instead, so
``freegait run DIR/scenario.toml`` runs the same episode again from any directory.
"""

from __future__ import annotations

import shutil
import tomllib
from pathlib import Path
from typing import TYPE_CHECKING, Any

import tomlkit

from freegait.outputs import AtomicFiles, to_json

if TYPE_CHECKING:
    from freegait.scenario import Scenario

#: Files :func:`write_outputs` writes into the output directory (a robot file besides, if the
#: scenario names one).
OUTPUT_FILES = ("metrics.json", "log.npz", "gait.png", "trajectory.png", "margin.png",
                "scenario.toml")
#: Stem of the copy of the scenario's robot file (its suffix is kept: robot.toml, robot.urdf).
ROBOT_COPY_STEM = "robot"


def robot_copy_name(robot_file: Path) -> str:
    """The model path written for the copy: ``robot.toml``, or ``./robot.urdf`` (a path
    that does not end in ``.toml`` needs a ``/`` to be read as a file)."""
    suffix = robot_file.suffix or ".toml"
    name = ROBOT_COPY_STEM + suffix
    return name if suffix == ".toml" else f"./{name}"


def self_contained_source(scenario: Scenario) -> tuple[str, Path | None]:
    """The scenario text to write into the outputs, and the robot file to copy beside it.

    When the scenario names a robot file, ``[robot] model`` is rewritten to the copy's name
    (comments and layout kept); otherwise the text is returned unchanged with ``None``.
    """
    robot_file = scenario.robot_file()
    if robot_file is None:
        return scenario.source, None
    copy_name = robot_copy_name(robot_file)
    if scenario.source:
        doc = tomlkit.parse(scenario.source)
        if "robot" not in doc:
            doc["robot"] = tomlkit.table()
        doc["robot"]["model"] = copy_name
        text = tomlkit.dumps(doc)
    else:  # built in code: no text to keep
        text = f'[robot]\nmodel = "{copy_name}"\n'
    if tomllib.loads(text).get("robot", {}).get("model") != copy_name:  # pragma: no cover
        raise RuntimeError("rewriting the robot model of the scenario failed")
    return text, robot_file


def write_outputs(result: Any, out_dir: str | Path) -> dict[str, Path]:
    """Write metrics, log, plots and the scenario (with its robot file) into ``out_dir``.

    All files are published together (:class:`~freegait.outputs.AtomicFiles`): an
    interrupted or failed write leaves none of them. ``result`` is a
    :class:`~freegait.run.EpisodeResult`.

    Returns:
        The written files, by name.
    """
    from freegait import plots

    log, scenario = result.log, result.scenario
    with AtomicFiles(out_dir) as files:
        files.write("metrics.json", to_json(result.metrics))
        log.save(files.path("log.npz"))
        plots.gait_diagram(log, files.path("gait.png"))
        if scenario is not None:
            plots.trajectory_plot(log, scenario.schedule, files.path("trajectory.png"),
                                  result.terrain)
        plots.margin_plot(log, files.path("margin.png"))
        if scenario is not None:
            text, robot_file = self_contained_source(scenario)
            files.write("scenario.toml", text)
            if robot_file is not None:
                name = Path(robot_copy_name(robot_file)).name
                shutil.copyfile(robot_file, files.path(name))
    return files.final
