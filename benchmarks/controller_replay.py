"""The controller alone, replayed over the benchmark's kinematic episode (docs/performance.md).

Runs the representative kinematic episode of ``freegait bench`` once, keeping every
observation the controller read, then steps a fresh controller over those observations
(so the simulator, the terrain and the log are left out) and prints the controller's CPU
time per tick; ``--profile`` prints a cProfile of the replay instead::

    .venv/bin/python benchmarks/controller_replay.py [--duration 20] [--profile [--sort tottime]]

Run it with ``PYTHONPATH`` pointing at another checkout's ``src`` to compare two versions
on the same minute of a shared machine (CPU time, medians).
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

import numpy as np

from freegait.bench_episode import representative_scenario_text
from freegait.controller import FreeGaitController
from freegait.episode import EpisodeStepper
from freegait.interface import Observation
from freegait.scenario import load_scenario


def record(duration: float, seed: int = 0) -> tuple[EpisodeStepper, list[Observation]]:
    """The episode's observations, tick by tick, as its own controller saw them."""
    scenario = load_scenario(representative_scenario_text("kinematic", duration, seed))
    episode = EpisodeStepper(scenario)
    seen: list[Observation] = []
    for _ in range(scenario.n_ticks):
        sensors = episode.sim.observe()
        command = episode.schedule.commands[episode.schedule.index_at(sensors.time)]
        obs = Observation(sensors, command)
        seen.append(obs)
        action = episode.controller.step(obs)
        episode.sim.apply(action)
        episode.sim.step()
    return episode, seen


def replay(controller: FreeGaitController, seen: list[Observation]) -> np.ndarray:
    """CPU time [s] of each tick of ``controller`` stepped over ``seen``."""
    controller.reset(seen[0].sensors)
    times = np.empty(len(seen))
    for k, obs in enumerate(seen):
        start = time.process_time()
        controller.step(obs)
        times[k] = time.process_time() - start
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated time [s]")
    parser.add_argument("--profile", action="store_true", help="print a cProfile instead")
    parser.add_argument(
        "--sort", default="cumulative", choices=["cumulative", "tottime", "ncalls"],
        help="the profile's order",
    )
    args = parser.parse_args()
    episode, seen = record(args.duration)
    controller = FreeGaitController(episode.robot, episode.scenario.controller)
    if args.profile:
        profile = cProfile.Profile(time.process_time)
        profile.runcall(replay, controller, seen)
        pstats.Stats(profile).sort_stats(args.sort).print_stats(40)
        return
    times = replay(controller, seen)
    print(f"controller CPU per tick: median {1e6 * np.median(times):.0f} us, "
          f"mean {1e6 * times.mean():.0f} us over {len(times)} ticks")


if __name__ == "__main__":
    main()
