"""The memory benchmark: log size and peak memory per simulated minute (kinematic).

Each measurement runs the representative kinematic episode (see :mod:`freegait.bench`) in a
fresh Python process, so that its peak resident memory is the episode's own; two lengths
give the growth per simulated minute (the difference), which says whether an hour-long
episode fits in memory.
"""

from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from freegait.bench import BenchConfig

_CHILD = "from freegait.bench_memory import measure; measure({minutes!r}, {seed!r})"


def measure(minutes: float, seed: int) -> None:
    """Run one episode of ``minutes`` and print its figures as JSON (in a child process)."""
    from freegait.bench import representative_scenario_text
    from freegait.run import run_episode
    from freegait.scenario import load_scenario

    text = representative_scenario_text("kinematic", 60.0 * minutes, seed)
    scenario = load_scenario(text)
    last = scenario.n_ticks - 1
    at_end: list[int] = []

    def on_tick(tick: int, _truth: object) -> None:
        if tick == last:  # the whole log is held, not yet built into arrays
            at_end.append(_resident_bytes())

    before = _peak_resident_bytes()
    result = run_episode(scenario, progress=False, on_tick=on_tick)
    peak = _peak_resident_bytes()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "log.npz"
        result.log.save(path)
        size = path.stat().st_size
    in_memory = sum(getattr(result.log, name).nbytes for name in vars(result.log)
                    if hasattr(getattr(result.log, name), "nbytes"))
    print(json.dumps({"minutes": minutes, "ticks": result.log.n_ticks,
                      "peak_rss_bytes": peak, "rss_before_bytes": before,
                      "rss_end_of_loop_bytes": at_end[0],
                      "log_file_bytes": size, "log_array_bytes": in_memory}))


def _peak_resident_bytes() -> int:
    """This process's peak resident memory [bytes]: ``VmHWM`` of ``/proc/self/status``.

    Not ``getrusage``'s ``ru_maxrss``: Linux carries that across ``exec`` from the parent, so
    a child of a large process would report the parent's size.
    """
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # not Linux


def _resident_bytes() -> int:
    """This process's resident memory now [bytes] (Linux ``/proc/self/statm``)."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * resource.getpagesize()


def _child(minutes: float, seed: int) -> dict[str, Any]:
    out = subprocess.run([sys.executable, "-c", _CHILD.format(minutes=minutes, seed=seed)],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def bench_memory(cfg: BenchConfig) -> dict[str, Any]:
    """Log size and peak memory per simulated minute, and an hour's extrapolation."""
    short, long = (0.05, 0.15) if cfg.quick else (1.0, 3.0)
    a, b = _child(short, cfg.seed), _child(long, cfg.seed)
    span = long - short
    # Growth of what the loop holds per simulated minute (the resident memory at its last
    # tick); the process's peak, set earlier by the set-up in short episodes, may hide it.
    growth = (b["rss_end_of_loop_bytes"] - a["rss_end_of_loop_bytes"]) / span
    peak_per_min = max(growth, (b["peak_rss_bytes"] - a["peak_rss_bytes"]) / span)
    return {
        "episodes_min": [short, long],
        "peak_rss_bytes": [a["peak_rss_bytes"], b["peak_rss_bytes"]],
        "rss_end_of_loop_bytes": [a["rss_end_of_loop_bytes"], b["rss_end_of_loop_bytes"]],
        "log_file_bytes_per_min": b["log_file_bytes"] / long,
        "log_array_bytes_per_min": b["log_array_bytes"] / long,
        "peak_memory_bytes_per_min": peak_per_min,
        "one_hour_peak_estimate_bytes": max(a["peak_rss_bytes"],
                                            a["rss_end_of_loop_bytes"]
                                            + peak_per_min * (60.0 - short)),
    }


__all__ = ["bench_memory", "measure"]
