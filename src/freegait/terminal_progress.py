"""Progress on stderr: a live bar on a terminal, a plain line now and then elsewhere.

A log file or a pipe gets no carriage-return redraws: at most one line every
:data:`PLAIN_INTERVAL_S` of wall time (none for short jobs), and nothing at the end, where
the caller prints its own summary.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import IO, Any, Protocol

#: Least wall time [s] between two plain progress lines when stderr is not a terminal.
PLAIN_INTERVAL_S = 30.0


class Progress(Protocol):
    def update(self, n: int = 1) -> Any: ...

    def close(self) -> Any: ...


class NoProgress:
    """Shows nothing."""

    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


class PlainProgress:
    """``desc: done/total unit (p %)`` lines, at most one per ``interval`` seconds."""

    def __init__(
        self,
        total: int,
        desc: str,
        unit: str,
        initial: int = 0,
        stream: IO[str] | None = None,
        interval: float = PLAIN_INTERVAL_S,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.total, self.desc, self.unit, self.done = total, desc, unit, initial
        self.stream = stream if stream is not None else sys.stderr
        self.interval, self.clock = interval, clock
        self.last = clock()

    def update(self, n: int = 1) -> None:
        self.done += n
        now = self.clock()
        if now - self.last >= self.interval:
            self.last = now
            share = 100.0 * self.done / self.total if self.total else 100.0
            print(f"{self.desc}: {self.done}/{self.total} {self.unit}s ({share:.0f} %)",
                  file=self.stream, flush=True)

    def close(self) -> None:
        pass


def progress_bar(
    total: int,
    desc: str,
    unit: str,
    *,
    initial: int = 0,
    enabled: bool = True,
    stream: IO[str] | None = None,
) -> Progress:
    """A tqdm bar when ``stream`` (default stderr) is a terminal, plain lines otherwise."""
    out = stream if stream is not None else sys.stderr
    if not enabled:
        return NoProgress()
    isatty = getattr(out, "isatty", None)
    if not (callable(isatty) and isatty()):
        return PlainProgress(total, desc, unit, initial, out)
    from tqdm import tqdm

    bar: Progress = tqdm(total=total, initial=initial, desc=desc, unit=unit, file=out,
                         leave=False, dynamic_ncols=True)
    return bar
