"""A live session written as a scenario (``[[commands]]`` with their times) and its outputs.

The scenario is the session's own, with ``duration`` set to the ticks driven and
``commands`` to the commands given, each at the simulated time of the first tick it was in
force; so ``freegait run`` on it steps the same ticks with the same commands.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any

import tomlkit

from freegait.command import DrivingCommand
from freegait.episode_outputs import write_outputs
from freegait.run import EpisodeResult
from freegait.scenario import Scenario, scenario_from_dict

#: The recorded scenario, among the outputs.
SCENARIO_NAME = "scenario.toml"


def command_table(t: float, command: DrivingCommand) -> dict[str, Any]:
    """A ``[[commands]]`` table that parses back to exactly ``command``."""
    if command.is_stop:
        return {"t": t, "stop": True}
    table: dict[str, Any] = {"t": t, "radius": command.radius, "crab": command.crab}
    for name in ("max_speed", "max_yaw_rate"):
        value = getattr(command, name)
        if math.isfinite(value):
            table[name] = value
    return table


def recorded_scenario(base: Scenario, pairs: list[tuple[float, DrivingCommand]],
                      ticks: int) -> Scenario:
    """``base`` with ``duration`` = ``ticks`` control periods and ``commands`` = ``pairs``."""
    # Edit the scenario's own text, so its comments and layout are kept.
    doc = tomlkit.parse(base.source) if base.source else tomlkit.document()
    for key in ("sim", "control_dt", "duration", "commands"):
        if key in doc:
            del doc[key]
    head = tomlkit.document()
    head.add(tomlkit.comment("Recorded with freegait drive: replay with freegait run."))
    head["sim"] = base.sim
    head["control_dt"] = base.control_dt
    head["duration"] = max(1, ticks) * base.control_dt
    commands = tomlkit.aot()
    for t, c in pairs:
        commands.append(tomlkit.item(command_table(t, c)))
    tail = tomlkit.document()
    tail["commands"] = commands
    text = tomlkit.dumps(head) + "\n" + tomlkit.dumps(doc).strip("\n") + "\n\n" + \
        tomlkit.dumps(tail)
    return scenario_from_dict(tomllib.loads(text), source=text, source_path=base.source_path)


def write_recording(session: Any, out_dir: str | Path) -> dict[str, Path]:
    """Write the session's scenario, metrics, log, plots and report into ``out_dir``."""
    from freegait.report import REPORT_NAME, write_report

    schedule = session.schedule()
    scenario = recorded_scenario(
        session.scenario, list(zip(schedule.times, schedule.commands, strict=True)),
        session.ticks,
    )
    live = session.result()
    result = EpisodeResult(live.log, live.metrics, scenario, live.terrain)
    files = write_outputs(result, out_dir)
    files[REPORT_NAME] = write_report(EpisodeResult(live.log, live.metrics, scenario,
                                                    live.terrain, files), out_dir)
    return files
