"""How big the results study is, and the values its tables iterate over."""

from __future__ import annotations

from dataclasses import dataclass

from freegait import validation as v

#: Gaits, forbidden-cell densities and duty delays [s] of the studies (their sweep files in
#: ``freegait/data/studies/`` list the same values).
GAITS = ("free", "tripod", "ripple", "wave")
DENSITIES = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)
DELAYS = (0.0, 0.05, 0.1, 0.2, 0.3, 0.5)


@dataclass(frozen=True)
class ResultsConfig:
    """How big the study is.

    Attributes:
        seeds: terrains per grid cell of the gait comparison (the issue asks for 30).
        duration: episode length [s] of the terrain sweeps.
        workers: parallel episodes (``None``: all cores).
        mujoco: also run the MuJoCo episodes.
    """

    seeds: int = 30
    duration: float = 15.0
    workers: int | None = None
    mujoco: bool = True

    def __post_init__(self) -> None:
        v.integer(self.seeds, "seeds", lo=1)
        v.real(self.duration, "duration", lo=0, lo_open=True, unit="s")
        if self.workers is not None:
            v.integer(self.workers, "--workers", lo=1)
