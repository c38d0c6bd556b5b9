"""``report.html``: one self-contained page summarising an episode.

The page embeds everything it shows, so it reads the same when opened from disk, mailed, or
moved: the video as a base64 ``data:video/mp4`` source (and a link to the neighbouring
``video.mp4``), the gait diagram, trajectory and margin plots as base64 PNGs, the metrics
table with units, the scenario text, and a summary of the robot, terrain and simulator. It
loads nothing from the network (no scripts, fonts or style sheets from elsewhere).

:func:`write_report` takes an :class:`~freegait.run.EpisodeResult` (as ``run_episode``
returns it) or an output directory written by ``freegait run``; the file is written under a
temporary name and renamed into place, so a reader never sees half a page.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import struct
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from freegait.outputs import json_safe, to_json, write_atomic
from freegait.sim.mujoco_options import MujocoOptions

#: The report's file name inside the output directory.
REPORT_NAME = "report.html"
#: Plots embedded in the report, in order, with their captions.
PLOTS = (
    ("gait.png", "Gait diagram: a dark bar while a leg supports, white while it swings."),
    ("trajectory.png", "Body path over the terrain (holes black), footholds at touchdown, "
                       "commanded path per command dashed."),
    ("margin.png", "Static stability margin over time; falls shaded."),
)

#: Units of the metrics, by key suffix (the README's metrics table).
_UNIT_SUFFIXES = (("_mps", "m/s"), ("_rad", "rad"), ("_m", "m"), ("_s", "s"))
#: What each metric means (short; the README has the full definitions).
METRIC_HELP = {
    "sim_time_s": "simulated time",
    "wall_time_s": "wall-clock time of the simulation loop",
    "ticks": "control ticks",
    "distance_m": "path length of the body centre, resampled every 5 cm (jitter-free)",
    "displacement_m": "net displacement of the body centre from start to end",
    "mean_speed_mps": "distance / simulated time",
    "yaw_change_rad": "net change of body yaw",
    "tracking_error_max_m": "largest distance of the body centre from the commanded path",
    "heading_error_max_rad": "largest body yaw error from the path heading",
    "falls": "ticks where the fall flag rises",
    "min_stability_margin_m": "smallest static stability margin",
    "mean_stability_margin_m": "mean static stability margin with support",
    "no_support_ticks": "ticks with no foot on the ground",
    "longitudinal_margin_min_m": "smallest longitudinal stability margin",
    "energy_margin_min_m": "smallest energy stability margin",
    "steps": "completed swings",
    "foothold_retries": "footholds refused by the ground and tried elsewhere",
    "workspace_violations": "ticks with a supporting foot outside its workspace",
    "deadlock_escapes": "escapes from a deadlock by trajectory-free balance",
    "duty_factor": "mean share of ticks in support",
    "stalled": "a stall of 3 s or more (longest_stall_s)",
    "stall_time_s": "time in 4 s windows of moving commands with under 5 cm of progress along them",
    "longest_stall_s": "longest stretch of such windows",
    "catches": "catch-reflex firings",
    "swing_aborts": "swings aborted back to their lift-off point",
    "rightings": "times the body was levelled before walking on (righting_tilt)",
    "longest_swing_s": "longest time a leg spent out of support",
    "segments": "per command: progress achieved / asked for",
    "commands": "commands in the scenario",
    "tripod_speed_mps": "theoretical tripod speed: stroke / swing duration",
    "speed_fraction": "mean speed / tripod speed",
}


def metric_unit(key: str) -> str:
    """The unit of a metric from its key's suffix ("" for counts and ratios)."""
    for suffix, unit in _UNIT_SUFFIXES:
        if key.endswith(suffix):
            return unit
    return ""


def png_size(data: bytes) -> tuple[int, int]:
    """(width, height) of a PNG from its IHDR chunk; ValueError if not a PNG."""
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        raise ValueError("not a PNG")
    width, height = struct.unpack(">II", data[16:24])
    return int(width), int(height)


def _format_value(value: Any) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            return str(value)
        if value == 0.0:
            return "0"
        return f"{value:.4g}" if abs(value) < 1e4 else f"{value:.6g}"
    if value is None:
        return "&ndash;"
    if isinstance(value, list) and all(isinstance(v, dict) for v in value):
        # Command segments: the share of the asked progress each achieved.
        shares = [v.get("progress_share") for v in value]
        return html.escape(", ".join(
            f"{v.get('kind', '?')} " + ("-" if x is None else f"{x:.2f}")
            for v, x in zip(value, shares, strict=True)))
    return html.escape(str(value))


def _b64(data: bytes) -> str:
    return base64.b64encode(data).decode("ascii")


class _Sources:
    """What the report shows, from a result or an output directory."""

    def __init__(self, source: Any, out_dir: Path) -> None:
        self.out_dir = out_dir
        if isinstance(source, (str, os.PathLike)):
            src = Path(source)
            self.metrics = json.loads((src / "metrics.json").read_text(encoding="utf-8"))
            scen = src / "scenario.toml"
            self.scenario_text = scen.read_text(encoding="utf-8") if scen.is_file() else None
            self.meta: dict[str, Any] = {}
            log_path = src / "log.npz"
            self.log = None
            if log_path.is_file():
                from freegait.log import EpisodeLog

                self.log = EpisodeLog.load(log_path)
                self.meta = dict(self.log.meta)
            self.scenario = None
            self.terrain = None
            self.files_dir = src
        else:
            self.metrics = json_safe(dict(source.metrics))
            self.scenario = source.scenario
            self.scenario_text = self.scenario.source if self.scenario is not None else None
            self.log = source.log
            self.meta = dict(source.log.meta)
            self.terrain = source.terrain
            self.files_dir = out_dir

    def plot(self, name: str) -> bytes | None:
        """The PNG bytes of a plot: from the directory, else drawn from the log."""
        path = self.files_dir / name
        if path.is_file():
            return path.read_bytes()
        if self.log is None:
            return None
        from freegait import plots

        with tempfile.TemporaryDirectory() as tmp:
            target = Path(tmp) / name
            if name == "gait.png":
                plots.gait_diagram(self.log, target)
            elif name == "margin.png":
                plots.margin_plot(self.log, target)
            elif name == "trajectory.png" and self.scenario is not None:
                plots.trajectory_plot(self.log, self.scenario.schedule, target, self.terrain)
            else:
                return None
            return target.read_bytes()

    def file(self, name: str) -> Path | None:
        path = self.files_dir / name
        return path if path.is_file() else None


def _summary_rows(src: _Sources) -> list[tuple[str, str]]:
    meta, m = src.meta, src.metrics
    rows: list[tuple[str, str]] = []
    robot = meta.get("robot")
    legs = meta.get("leg_names")
    if robot is not None:
        text = str(robot)
        if legs:
            text += f" ({len(legs)} legs: {' '.join(legs)})"
        rows.append(("robot", text))
    terrain = meta.get("terrain")
    if terrain is not None:
        rows.append(("terrain", to_json(terrain, indent=None)))
    sim = meta.get("sim")
    if sim is not None:
        text = str(sim)
        if meta.get("control_dt") is not None:
            text += f", control period {float(meta['control_dt']) * 1000:g} ms"
        if src.scenario is not None and sim == "mujoco":
            opts, defaults = src.scenario.mujoco.as_table(), MujocoOptions().as_table()
            text += f", physics step {float(opts['physics_dt']) * 1000:g} ms"
            extra = {k: v for k, v in opts.items() if k != "physics_dt" and v != defaults[k]}
            if extra:
                text += f", options {to_json(extra, indent=None)}"
        rows.append(("simulator", text))
    if meta.get("seed") is not None:
        rows.append(("seed", str(meta["seed"])))
    sim_time, wall = m.get("sim_time_s"), m.get("wall_time_s")
    if isinstance(sim_time, (int, float)) and isinstance(wall, (int, float)) and wall > 0:
        rows.append(("time", f"{sim_time:.2f} s simulated in {wall:.2f} s of wall time "
                             f"({sim_time / wall:.1f}x real time)"))
    if meta.get("speed") is not None:
        rows.append(("controller speed limit", f"{float(meta['speed']):g} m/s"))
    commands = meta.get("commands")
    if commands:
        parts = []
        for c in commands:
            parts.append(f"t = {float(c['t']):g} s: radius {c['radius']}, crab {c['crab']:.3g}")
        rows.append(("commands", "; ".join(parts)))
    return rows


_STYLE = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2em auto;
       max-width: 72em; padding: 0 1em; color: #222; background: #fff; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em;
     border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; } td, th { padding: 0.2em 0.8em; text-align: left;
     border-bottom: 1px solid #eee; vertical-align: top; }
td.value { text-align: right; font-variant-numeric: tabular-nums; }
td.help { color: #666; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; font-size: 0.9em; }
figure { margin: 1em 0; } figcaption { color: #555; font-size: 0.9em; }
img, video { max-width: 100%; height: auto; border: 1px solid #ddd; }
.flag-bad { color: #b00; font-weight: bold; }
"""


def _title(meta: Mapping[str, Any]) -> str:
    title = "freegait episode"
    if meta.get("robot"):
        title += f": {meta['robot']}"
        terrain = meta.get("terrain")
        if isinstance(terrain, Mapping) and terrain.get("kind"):
            title += f" on {terrain['kind']} terrain"
        if meta.get("sim"):
            title += f" ({meta['sim']})"
    return title


def _verdict(m: Mapping[str, Any]) -> list[str]:
    falls = m.get("falls")
    verdict = []
    if isinstance(falls, int):
        cls = ' class="flag-bad"' if falls else ""
        verdict.append(f"<span{cls}>falls: {falls}</span>")
    if isinstance(m.get("distance_m"), (int, float)):
        verdict.append(f"distance {m['distance_m']:.3f} m")
    if isinstance(m.get("mean_speed_mps"), (int, float)):
        verdict.append(f"mean speed {m['mean_speed_mps']:.3f} m/s")
    if m.get("stalled"):
        verdict.append('<span class="flag-bad">stalled</span>')
    return [f"<p>{' &middot; '.join(verdict)}</p>"] if verdict else []


def _video(src: _Sources) -> list[str]:
    video = src.file("video.mp4")
    if video is None:
        return []
    poster = src.file("poster.png")
    poster_attr = (f' poster="data:image/png;base64,{_b64(poster.read_bytes())}"'
                   if poster is not None else "")
    return [
        '<h2 id="video">Video</h2>',
        f'<video id="episode-video" controls muted playsinline preload="metadata"'
        f'{poster_attr}><source type="video/mp4" '
        f'src="data:video/mp4;base64,{_b64(video.read_bytes())}">'
        "Your browser cannot play embedded H.264 video.</video>",
        '<p>Also beside this page: <a href="video.mp4">video.mp4</a>. '
        "The red arrow is the commanded direction of motion, the green lines the "
        "support polygon.</p>",
    ]


def _plots(src: _Sources) -> list[str]:
    esc = html.escape
    parts = ['<h2 id="plots">Plots</h2>']
    for name, caption in PLOTS:
        data = src.plot(name)
        if data is None:
            continue
        w, h = png_size(data)
        stem = name.rsplit(".", 1)[0]
        parts.append(
            f'<figure id="plot-{stem}"><img alt="{esc(stem)}" data-file="{esc(name)}" '
            f'width="{w}" height="{h}" src="data:image/png;base64,{_b64(data)}">'
            f"<figcaption>{esc(caption)}</figcaption></figure>"
        )
    return parts


def _metrics_table(m: Mapping[str, Any]) -> list[str]:
    esc = html.escape
    parts = ['<h2 id="metrics">Metrics</h2>',
             '<table id="metrics-table"><tr><th>metric</th><th>value</th><th>unit</th>'
             "<th>meaning</th></tr>"]
    for key, value in m.items():
        raw = esc(to_json(value, indent=None), quote=True)
        parts.append(
            f'<tr data-key="{esc(key)}"><td><code>{esc(key)}</code></td>'
            f'<td class="value" data-value="{raw}">{_format_value(value)}</td>'
            f"<td>{esc(metric_unit(key))}</td><td class=\"help\">"
            f"{esc(METRIC_HELP.get(key, ''))}</td></tr>"
        )
    parts.append("</table>")
    return parts


def render_report(source: Any, out_dir: str | os.PathLike[str]) -> str:
    """The HTML text of the report (see :func:`write_report`)."""
    src = _Sources(source, Path(out_dir))
    esc = html.escape
    title = _title(src.meta)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{esc(title)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{esc(title)}</h1>",
        *_verdict(src.metrics),
        '<h2 id="summary">Summary</h2><table class="summary">',
        *(f"<tr><th>{esc(name)}</th><td>{esc(value)}</td></tr>"
          for name, value in _summary_rows(src)),
        "</table>",
        *_video(src),
        *_plots(src),
        *_metrics_table(src.metrics),
    ]
    if src.scenario_text is not None:
        parts.append('<h2 id="scenario">Scenario</h2>')
        parts.append(f'<pre id="scenario-source">{esc(src.scenario_text)}</pre>')
    parts.append("<p><small>Written by freegait. Everything on this page is embedded in it."
                 "</small></p></body></html>")
    return "\n".join(parts) + "\n"


def write_report(source: Any, out_dir: str | os.PathLike[str] | None = None) -> Path:
    """Write ``report.html`` for an episode and return its path.

    Args:
        source: an :class:`~freegait.run.EpisodeResult`, or the path of an output directory
            written by ``freegait run`` (metrics.json, plots, scenario.toml, log.npz, and
            video.mp4 / poster.png when recorded).
        out_dir: directory for ``report.html`` (created if missing); default the output
            directory given as ``source``. Plots and video are taken from it when present;
            a result's plots are drawn from its log otherwise.
    """
    if out_dir is None:
        if not isinstance(source, (str, os.PathLike)):
            raise TypeError("write_report: out_dir is needed when source is a result")
        out_dir = source
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    text = render_report(source, out)
    return write_atomic(out / REPORT_NAME, text)


__all__ = ["PLOTS", "REPORT_NAME", "metric_unit", "png_size", "render_report", "write_report"]
