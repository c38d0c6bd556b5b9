"""Sweep-file text shared by the sweep tests."""

from __future__ import annotations


def base(
    duration: float | None = None, *, control_dt: float | None = None, terrain: str | None = None
) -> str:
    """A sweep file's ``[base]``: ``duration`` [s], ``control_dt`` [s] and a terrain kind when
    given, and one command, straight ahead from t = 0."""
    lines = ["[base]"]
    if duration is not None:
        lines.append(f"duration = {duration!r}")
    if control_dt is not None:
        lines.append(f"control_dt = {control_dt!r}")
    if terrain is not None:
        lines += ["[base.terrain]", f'kind = "{terrain}"']
    lines += ["[[base.commands]]", "t = 0", "radius = inf"]
    return "\n".join(lines) + "\n"
