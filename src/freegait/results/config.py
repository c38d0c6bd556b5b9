"""How big the results study is, and the values its tables iterate over."""

from __future__ import annotations

from dataclasses import dataclass

from freegait import validation as v

#: Gaits, forbidden-cell densities and duty delays [s] of the studies (their sweep files in
#: ``freegait/data/studies/`` list the same values).
GAITS = ("free", "tripod", "tripod_adaptive")
DENSITIES = (0.1, 0.2, 0.3, 0.4)
DELAYS = (0.0, 0.05, 0.1, 0.2, 0.3, 0.5)
#: The simulators every study runs on, the one that judges first.
SIMS = ("mujoco", "kinematic")


@dataclass(frozen=True)
class ResultsConfig:
    """How big the study is.

    Attributes:
        seeds: terrains per grid cell of every study.
        duration: episode length [s] of the terrain sweeps.
        workers: parallel episodes (``None``: all cores).
        mujoco: also run every study in MuJoCo (else kinematic only).
    """

    seeds: int = 30
    duration: float = 8.0
    workers: int | None = None
    mujoco: bool = True

    def __post_init__(self) -> None:
        v.integer(self.seeds, "seeds", lo=1)
        v.real(self.duration, "duration", lo=0, lo_open=True, unit="s")
        if self.workers is not None:
            v.integer(self.workers, "--workers", lo=1)
