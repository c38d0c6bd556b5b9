"""Episode plots: gait diagram (phases and events), body trajectory over the terrain,
stability margin.

Each function writes one PNG and returns a :class:`PlotFrame`: where the data axes landed in
the image, in pixels, so that a reader (or a test) can map data to pixels.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from numpy.typing import NDArray

from freegait.command import CommandSchedule
from freegait.log import EpisodeLog
from freegait.paths import SegmentPath, segment_paths

SUPPORT_COLOUR = "#202020"
SWING_COLOUR = "#ffffff"
LIFT_COLOUR = "#9ecae1"
LOWER_COLOUR = "#fdae6b"
DPI = 100


@dataclass(frozen=True)
class PlotFrame:
    """The data axes of a written image.

    Attributes:
        left, top, right, bottom: axes edges [px] in the image (origin top left).
        xlim, ylim: data limits of the axes.
        width, height: image size [px].
    """

    left: float
    top: float
    right: float
    bottom: float
    xlim: tuple[float, float]
    ylim: tuple[float, float]
    width: int
    height: int

    def to_pixel(self, x: float, y: float) -> tuple[int, int]:
        """Image ``(column, row)`` of the data point ``(x, y)`` (linear axes)."""
        fx = (x - self.xlim[0]) / (self.xlim[1] - self.xlim[0])
        fy = (y - self.ylim[0]) / (self.ylim[1] - self.ylim[0])
        col = self.left + fx * (self.right - self.left)
        row = self.bottom - fy * (self.bottom - self.top)
        return round(col), round(row)


def _figure(width: float, height: float) -> tuple[Figure, Any]:
    # Agg canvas on a bare Figure: headless, and leaves pyplot's global backend alone.
    fig = Figure(figsize=(width, height), dpi=DPI)
    FigureCanvasAgg(fig)
    return fig, fig.subplots()


def _save(fig: Figure, ax: Any, path: str | Path) -> PlotFrame:
    fig.canvas.draw()
    width, height = (int(v) for v in fig.canvas.get_width_height())
    box = ax.get_window_extent()
    # Pin the image size: a tight bounding box would move the axes after they were measured.
    fig.savefig(path, dpi=DPI, format="png")
    return PlotFrame(
        left=float(box.x0), top=float(height - box.y1), right=float(box.x1),
        bottom=float(height - box.y0), xlim=tuple(ax.get_xlim()), ylim=tuple(ax.get_ylim()),
        width=width, height=height,
    )


def _leg_names(log: EpisodeLog) -> list[str]:
    n = log.stance.shape[1] if log.stance.ndim == 2 else 0
    names = log.meta.get("leg_names")
    return list(names) if names is not None and len(names) == n else [f"leg {i}" for i in range(n)]


#: Colours of the gait diagram by phase code (:data:`freegait.log.PHASE_CODES`).
PHASE_COLOURS = (SUPPORT_COLOUR, LIFT_COLOUR, SWING_COLOUR, LOWER_COLOUR)
#: How events are marked on the gait diagram: kind -> (marker, colour, label).
EVENT_MARKS = {
    "refusal": ("|", "tab:red", "foothold refused"),
    "catch": ("v", "tab:orange", "catch reflex"),
    "abort": ("x", "tab:purple", "swing aborted"),
    "restep": ("^", "tab:green", "re-step"),
}


def _phase_image(log: EpisodeLog) -> tuple[NDArray[np.float64], ListedColormap, str]:
    if log.phase is not None:
        return (np.asarray(log.phase, dtype=float), ListedColormap(list(PHASE_COLOURS)),
                "gait diagram: dark = support, blue = lift, white = transfer, orange = lower")
    return (np.asarray(log.stance, dtype=float),
            ListedColormap([SWING_COLOUR, SUPPORT_COLOUR]),
            "gait diagram: dark = support, white = swing")


def _mark_events(ax: Any, log: EpisodeLog, n: int) -> bool:
    """Events on the leg rows (escapes as lines across); True when any was drawn."""
    drawn = False
    for kind, (marker, colour, label) in EVENT_MARKS.items():
        ev = log.events_of(kind)
        ev = ev[(ev["leg"] >= 0) & (ev["leg"] < n)]
        if len(ev):
            size = 14 if marker == "|" else 6
            ax.plot(ev["time"], ev["leg"], linestyle="none", marker=marker, color=colour,
                    markersize=size, markeredgewidth=1.5, label=label)
            drawn = True
    escapes = log.events_of("escape")
    for i, t in enumerate(escapes["time"]):
        ax.axvline(float(t), color="tab:cyan", linestyle="--", linewidth=1.2,
                   label="deadlock escape" if i == 0 else None)
        drawn = True
    return drawn


def gait_diagram(log: EpisodeLog, path: str | Path) -> PlotFrame:
    """The classic gait diagram: one row per leg (ring order, top to bottom), a dark bar
    while the leg supports and white while it swings, against time [s].

    With a logged ``phase``, the swing is split into lift (blue), transfer (white) and lower
    (orange); logged events are marked on their leg's row (:data:`EVENT_MARKS`), deadlock
    escapes as dashed lines across all rows.
    """
    names = _leg_names(log)
    n = len(names)
    image, cmap, title = _phase_image(log)
    fig, ax = _figure(10, 0.45 * n + 1.4 + (0.5 if len(log.events) else 0.0))
    t = np.asarray(log.time, dtype=float)
    dt = float(log.meta.get("control_dt", t[1] - t[0] if len(t) > 1 else 1.0))
    t0, t1 = (t[0] - dt, t[-1]) if len(t) else (0.0, 1.0)
    # Row i spans y in [i - 0.5, i + 0.5]; tick k covers the interval that ends at time[k].
    ax.imshow(
        image.T, aspect="auto", interpolation="nearest", cmap=cmap, vmin=-0.5,
        vmax=cmap.N - 0.5, extent=(t0, t1, n - 0.5, -0.5),
    )
    for i in range(n + 1):
        ax.axhline(i - 0.5, color="#999999", linewidth=0.8)
    if _mark_events(ax, log, n):
        ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.08), ncol=5, fontsize=8,
                  frameon=False)
    ax.set_yticks(range(n), names)
    ax.set_ylim(n - 0.5, -0.5)
    ax.set_xlim(t0, t1)
    ax.set_xlabel("time [s]")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, ax, path)


def _touchdowns(log: EpisodeLog) -> Any:
    """Foot positions [m] at every touchdown (rising edge of ground contact), (k, 3)."""
    contact = np.asarray(log.contact, dtype=bool)
    if contact.size == 0:
        return np.zeros((0, 3))
    rising = contact & ~np.vstack([contact[:1], contact[:-1]])
    rising[0] = contact[0]  # initial stance counts as footholds
    return np.asarray(log.feet_in_world)[rising]


def trajectory_plot(
    log: EpisodeLog, schedule: CommandSchedule, path: str | Path, terrain: Any = None
) -> PlotFrame:
    """Body path in the ground plane, footholds (dots), commanded paths (dashed), start and
    end markers; over the terrain's height (and its holes, in black) when given."""
    xy = np.asarray(log.body_xyz)[:, :2]
    feet = _touchdowns(log)
    lo, hi = _square_view(np.vstack([xy, feet[:, :2]]) if len(feet) else xy)
    fig, ax = _figure(7, 7)
    if terrain is not None:
        _draw_terrain(fig, ax, terrain, lo, hi)
    if len(feet):
        ax.plot(feet[:, 0], feet[:, 1], ".", color="tab:orange", markersize=4,
                label="footholds")
    ax.plot(xy[:, 0], xy[:, 1], "-", color="tab:red", linewidth=2.5, label="body centre")
    # Commanded paths on top: with good tracking they would hide under the body path.
    for seg in segment_paths(log, schedule):
        _draw_commanded(ax, seg, xy[seg.first : seg.last + 1])
    ax.plot(*xy[0], "o", color="tab:green", markersize=9, label="start")
    ax.plot(*xy[-1], "s", color="tab:purple", markersize=9, label="end")
    ax.plot([], [], "--", color="tab:blue", label="commanded path")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("body trajectory")
    ax.legend(loc="upper left", fontsize=8, framealpha=0.85)
    fig.tight_layout()
    return _save(fig, ax, path)


#: Margin [m] around the plotted points, and terrain samples per side of the view.
VIEW_MARGIN = 0.15
TERRAIN_SAMPLES = 240


def _square_view(pts: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lower-left and upper-right corners [m] of a square around ``pts`` (k, 2): equal
    aspect without empty bands."""
    lo, hi = pts.min(axis=0) - VIEW_MARGIN, pts.max(axis=0) + VIEW_MARGIN
    centre, half = 0.5 * (lo + hi), 0.5 * max(hi - lo)
    return centre - half, centre + half


def _draw_terrain(fig: Figure, ax: Any, terrain: Any, lo: NDArray[np.float64],
                  hi: NDArray[np.float64]) -> None:
    """Ground height as an image (with a colour scale unless level), holes in black."""
    xs = np.linspace(lo[0], hi[0], TERRAIN_SAMPLES)
    ys = np.linspace(lo[1], hi[1], TERRAIN_SAMPLES)
    gx, gy = np.meshgrid(xs, ys)
    height = np.asarray(terrain.surface(gx, gy), dtype=float)
    solid = np.asarray(terrain.solid(gx, gy), dtype=bool)
    extent = (lo[0], hi[0], lo[1], hi[1])
    image = ax.imshow(height, origin="lower", extent=extent, cmap="terrain",
                      interpolation="nearest")
    if np.ptp(height) > 1e-9:  # a colour scale of a level ground says nothing
        fig.colorbar(image, ax=ax, shrink=0.7, label="ground height [m]")
    holes = np.ma.masked_where(solid, np.ones_like(height))
    ax.imshow(holes, origin="lower", extent=extent, cmap=ListedColormap(["black"]),
              interpolation="nearest")


def _draw_commanded(ax: Any, seg: SegmentPath, seg_xy: NDArray[np.float64]) -> None:
    """One segment's commanded path, as far as the body went along it: a dashed line or
    arc, or a cross where a turn on the spot stands."""
    if seg.kind == "line":
        reach = max(float(np.max((seg_xy - seg.start_xy) @ seg.direction)), 0.0)
        line = np.stack([seg.start_xy, seg.start_xy + reach * seg.direction])
        ax.plot(line[:, 0], line[:, 1], "--", color="tab:blue", linewidth=1.4)
    elif seg.kind == "arc":
        swept = np.unwrap(np.r_[0.0, seg.swept_angle(seg_xy)])
        angles = np.linspace(0.0, swept[-1], 100)
        a0 = np.arctan2(*(seg.start_xy - seg.centre)[::-1])
        arc = seg.centre + seg.radius * np.stack(
            [np.cos(a0 + angles), np.sin(a0 + angles)], axis=1
        )
        ax.plot(arc[:, 0], arc[:, 1], "--", color="tab:blue", linewidth=1.4)
    else:
        ax.plot(*seg.start_xy, "x", color="tab:blue", markersize=8)


def margin_plot(log: EpisodeLog, path: str | Path) -> PlotFrame:
    """Static stability margin [m] over time, the fall threshold 0, and falls shaded red."""
    t = np.asarray(log.time, dtype=float)
    margin = np.asarray(log.margin, dtype=float)
    fig, ax = _figure(10, 3.6)
    shown = np.where(np.isfinite(margin), margin, np.nan)
    ax.plot(t, shown, color="tab:blue", linewidth=1.2, label="stability margin")
    ax.axhline(0.0, color="black", linewidth=1.0, label="fall threshold")
    required = log.meta.get("stability_margin")
    if required is not None:
        ax.axhline(float(required), color="tab:green", linestyle="--", linewidth=1.0,
                   label="required to lift a leg")
    fallen = np.asarray(log.fallen, dtype=bool)
    if fallen.any():
        edges = np.flatnonzero(np.diff(np.r_[0, fallen.astype(int), 0]))
        dt = float(log.meta.get("control_dt", 0.0))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            ax.axvspan(t[start] - dt, t[stop - 1], color="tab:red", alpha=0.3, linewidth=0)
        ax.axvspan(0, 0, color="tab:red", alpha=0.3, label="fallen")
    finite = margin[np.isfinite(margin)]
    top = max(float(finite.max()) if finite.size else 0.05, 0.01)
    bottom = min(float(finite.min()) if finite.size else 0.0, -0.1 * top)
    pad = 0.05 * (top - bottom)
    ax.set_ylim(bottom - pad, top + pad)
    if len(t):
        ax.set_xlim(float(t[0]), float(t[-1]))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("margin [m]")
    ax.set_title("static stability margin")
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return _save(fig, ax, path)
