"""The studies of the results page, as data: sweep files and episode tables in
``freegait/data/studies/``, scaled by :class:`~freegait.results.config.ResultsConfig`."""

from __future__ import annotations

import copy
import sys
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from freegait.results.config import ResultsConfig

STUDIES = ("transitions", "gaits", "memory", "balance", "delay", "stances")


@dataclass(frozen=True)
class Scaling:
    """How a study follows the options: its episode length and its number of seeds.

    Attributes:
        duration: set ``base.duration`` to ``ResultsConfig.duration``.
        seed_axis: the axis of seeds resized to ``ResultsConfig.seeds``, if any.
    """

    duration: bool = False
    seed_axis: str | None = None


SCALING = {
    "transitions": Scaling(seed_axis="seed"),
    "gaits": Scaling(duration=True, seed_axis="seed"),
    "memory": Scaling(duration=True, seed_axis="seed"),
    "balance": Scaling(duration=True, seed_axis="seed"),
    "delay": Scaling(duration=True, seed_axis="seed"),
    "stances": Scaling(),
}


def _data(name: str) -> dict[str, Any]:
    text = resources.files("freegait").joinpath(f"data/studies/{name}.toml").read_text("utf-8")
    return tomllib.loads(text)


def study_data(name: str, cfg: ResultsConfig) -> dict[str, Any]:
    """The sweep file of study ``name`` (parsed), scaled to ``cfg``."""
    data = copy.deepcopy(_data(name))
    scaling = SCALING[name]
    if scaling.duration:
        data["base"]["duration"] = cfg.duration
    if scaling.seed_axis is not None:
        data["axes"][scaling.seed_axis] = {"range": cfg.seeds}
    if not cfg.mujoco and "sim" in data["axes"]:
        data["axes"]["sim"] = ["kinematic"]
    return data


def study_spec(name: str, cfg: ResultsConfig) -> Any:
    """The :class:`~freegait.sweep.spec.SweepSpec` of study ``name``."""
    from freegait.sweep.spec import sweep_from_dict

    return sweep_from_dict(study_data(name, cfg))


def episodes_data() -> dict[str, Any]:
    """The single episodes of the page (``flat_ground`` and the ``mujoco`` cases)."""
    return _data("episodes")


def scenario_data(case: dict[str, Any], sim: str = "kinematic",
                  duration: float = 10.0) -> dict[str, Any]:
    """A scenario (parsed TOML) from a case of :func:`episodes_data`."""
    out: dict[str, Any] = {"duration": case.get("duration", duration), "sim": sim,
                           "commands": copy.deepcopy(case["commands"])}
    for key in ("terrain", "controller"):
        if key in case:
            out[key] = copy.deepcopy(case[key])
    return out


def log(message: str) -> None:
    print(f"freegait: results: {message}", file=sys.stderr)


def run_study(name: str, work: Path, cfg: ResultsConfig, progress: bool) -> dict[str, Any]:
    """Run (or resume) study ``name`` in ``work/<name>``; returns its summary."""
    from freegait.sweep import run_sweep

    spec = study_spec(name, cfg)
    out = work / spec.name
    outcome = run_sweep(spec, out, workers=cfg.workers, force=True, progress=progress)
    log(f"sweep {spec.name}: {outcome.total} episodes ({outcome.ran} run now) in {out}")
    summary: dict[str, Any] = outcome.summary
    return summary


def episode(data: dict[str, Any]) -> dict[str, Any]:
    """Run one scenario (parsed TOML); its metrics, log meta and log."""
    from freegait.run import run_episode
    from freegait.scenario import scenario_from_dict

    result = run_episode(scenario_from_dict(data), progress=False)
    return {"metrics": result.metrics, "meta": result.log.meta, "log": result.log}
