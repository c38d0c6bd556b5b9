"""Compiling a robot description's :class:`mujoco.MjSpec`: failures and warnings in our terms.

MuJoCo's compiler reports a bad description by raising ``ValueError``, and its warnings
(a joint whose limits are equal, ...) by writing them to ``MUJOCO_LOG.TXT`` in the working
directory. Here a failure is a :class:`RobotModelError` naming the file, and warnings are
collected so that the caller prints them as one line each.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from typing import TYPE_CHECKING

from freegait.errors import RobotModelError

if TYPE_CHECKING:
    import mujoco


def compile_spec(spec: mujoco.MjSpec, source: str) -> mujoco.MjModel:
    """``spec.compile()``, refused with MuJoCo's reason on one line when it fails."""
    try:
        return spec.compile()
    except ValueError as exc:
        raise RobotModelError("robot.model", f"{source}: MuJoCo cannot compile it: "
                              f"{' '.join(str(exc).split())}") from None


@contextlib.contextmanager
def mujoco_warnings(notes: list[str]) -> Iterator[None]:
    """MuJoCo's warnings within the block go into ``notes`` (as ``MuJoCo: ...``), not into
    a log file in the working directory."""
    import mujoco

    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda text: notes.append(f"MuJoCo: {' '.join(text.split())}"))
    try:
        yield
    finally:
        mujoco.set_mju_user_warning(previous)
