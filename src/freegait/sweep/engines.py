"""Engines that run a sweep's episodes: processes on this machine, or Ray tasks.

Every engine runs :func:`run_task` on ``(episode id, scenario)`` pairs and hands each record
to a callback in the driving process, which alone writes the results store. Episodes are
deterministic, so the engine and the number of workers change only the wall time.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import signal
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from freegait.errors import ConfigError, FreegaitError

ENGINES = ("local", "ray")
#: Times a local pool whose worker died is restarted before the sweep gives up.
POOL_RESTARTS = 3
#: Episodes handed out per worker at a time (the rest are built only as workers free up).
IN_FLIGHT_PER_WORKER = 2

Task = tuple[str, Any]
Record = dict[str, Any]


def default_workers() -> int:
    """Number of CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def run_task(task: Task) -> Record:
    """Run one episode; never raises for a failing episode (the error is recorded)."""
    from freegait.run import run_episode

    episode_id, scenario = task
    start = time.perf_counter()
    try:
        result = run_episode(scenario, progress=False)
    except Exception as exc:
        last = traceback.extract_tb(exc.__traceback__)[-1:] or None
        where = f" ({last[0].filename.rsplit('/', 1)[-1]}:{last[0].lineno})" if last else ""
        return {"id": episode_id, "metrics": None,
                "error": f"{type(exc).__name__}: {exc}{where}",
                "wall_time_s": time.perf_counter() - start}
    metrics = dict(result.metrics)
    wall = float(metrics.pop("wall_time_s", time.perf_counter() - start))
    return {"id": episode_id, "metrics": metrics, "error": None, "wall_time_s": wall}


def _ignore_sigint() -> None:
    """Workers leave Ctrl-C to the driving process, which stops them."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def process_pool(workers: int) -> cf.ProcessPoolExecutor:
    """A pool of fresh interpreters (``spawn``: no state inherited from the driver)."""
    return cf.ProcessPoolExecutor(
        max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
        initializer=_ignore_sigint,
    )


def _kill_pool(pool: cf.ProcessPoolExecutor) -> None:
    processes = dict(getattr(pool, "_processes", None) or {})
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes.values():
        with contextlib.suppress(Exception):
            proc.terminate()
    for proc in processes.values():
        with contextlib.suppress(Exception):
            proc.join(timeout=5)


class LocalEngine:
    """Processes on this machine; ``workers == 1`` runs in this process."""

    name = "local"

    def __init__(self, workers: int) -> None:
        self.workers = workers

    def describe(self) -> str:
        if self.workers == 1:
            return "local engine, in-process"
        return f"local engine, {self.workers} worker processes"

    def run(self, tasks: Iterable[Task], on_record: Callable[[Record], None]) -> None:
        """Run ``tasks`` (taken from the iterable only as workers free up)."""
        it = iter(tasks)
        if self.workers == 1:
            for task in it:
                on_record(run_task(task))
            return
        pending: dict[str, Task] = {}  # submitted, not yet recorded (resubmitted on restart)
        restarts = 0
        while True:
            pool = process_pool(self.workers)
            try:
                self._drain(pool, it, pending, on_record)
                return
            except cf.process.BrokenProcessPool:
                restarts += 1
                if restarts > POOL_RESTARTS:
                    raise FreegaitError(
                        f"worker processes died {restarts} times; the finished episodes are "
                        "saved: run the same command again to resume the rest"
                    ) from None
            except BaseException:
                _kill_pool(pool)
                raise
            finally:
                pool.shutdown(wait=True, cancel_futures=True)

    def _drain(
        self,
        pool: cf.ProcessPoolExecutor,
        it: Iterator[Task],
        pending: dict[str, Task],
        on_record: Callable[[Record], None],
    ) -> None:
        futures = {pool.submit(run_task, t) for t in pending.values()}
        limit = IN_FLIGHT_PER_WORKER * self.workers
        exhausted = False
        while True:
            while not exhausted and len(futures) < limit:
                task = next(it, None)
                if task is None:
                    exhausted = True
                    break
                pending[task[0]] = task
                futures.add(pool.submit(run_task, task))
            if not futures:
                return
            done, futures = cf.wait(futures, return_when=cf.FIRST_COMPLETED)
            for fut in done:
                record = fut.result()
                pending.pop(record["id"], None)
                on_record(record)


class RayEngine:
    """Each episode a Ray task, on a cluster (``address``) or a local Ray instance."""

    name = "ray"

    def __init__(self, workers: int, address: str | None = None) -> None:
        self.workers = workers
        self.address = address

    def describe(self) -> str:
        if self.address:
            return f"ray engine, cluster at {self.address}"
        return f"ray engine, local instance with {self.workers} CPUs"

    @staticmethod
    def _import_ray() -> Any:
        try:
            import ray
        except ImportError:
            raise ConfigError(
                "--engine", "ray is not installed; install the extra: pip install 'freegait[ray]'"
            ) from None
        return ray

    def run(self, tasks: Iterable[Task], on_record: Callable[[Record], None]) -> None:
        ray = self._import_ray()
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False,
                                  "logging_level": "ERROR", "configure_logging": True}
        try:
            if self.address:
                ray.init(address=self.address, **kwargs)
            else:
                ray.init(num_cpus=self.workers, **kwargs)
        except ConnectionError as exc:
            raise ConfigError("--address", f"cannot connect to Ray at {self.address}: {exc}")\
                from None
        pending: list[Any] = []
        try:
            remote = ray.remote(num_cpus=1, max_retries=POOL_RESTARTS)(run_task)
            it = iter(tasks)
            exhausted = False
            while True:
                while not exhausted and len(pending) < IN_FLIGHT_PER_WORKER * self.workers:
                    task = next(it, None)
                    if task is None:
                        exhausted = True
                        break
                    pending.append(remote.remote(task))
                if not pending:
                    return
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    try:
                        record = ray.get(ref)
                    except ray.exceptions.RayError as exc:
                        raise FreegaitError(
                            f"a Ray task failed ({type(exc).__name__}); the finished episodes "
                            "are saved: run the same command again to resume"
                        ) from None
                    on_record(record)
        except BaseException:
            for ref in pending:
                with contextlib.suppress(Exception):
                    ray.cancel(ref, force=True)
            raise
        finally:
            ray.shutdown()


def make_engine(name: str, workers: int, address: str | None = None) -> LocalEngine | RayEngine:
    if name not in ENGINES:
        raise ConfigError("--engine", f"must be one of {', '.join(ENGINES)}, got {name!r}")
    if not isinstance(workers, int) or workers < 1:
        raise ConfigError("--workers", f"must be an integer >= 1, got {workers!r}")
    if address is not None and name != "ray":
        raise ConfigError("--address", "only with --engine ray")
    if name == "ray":
        RayEngine._import_ray()
        return RayEngine(workers, address)
    return LocalEngine(workers)

