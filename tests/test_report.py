"""report.html: one self-contained page whose images, metrics and video are the run's own."""

from __future__ import annotations

import base64
import importlib.util
import json
from html.parser import HTMLParser
from pathlib import Path

import pytest

from freegait import cli
from freegait.report import REPORT_NAME, png_size, write_report
from freegait.run import run_episode
from freegait.scenario import load_scenario

SHORT = """
duration = 1.5
seed = 2
[terrain]
kind = "forbidden_cells"
density = 0.1
[[commands]]
t = 0.0
radius = inf
[[commands]]
t = 0.8
radius = 0.5
"""


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.imgs: list[dict[str, str]] = []
        self.sources: list[dict[str, str]] = []
        self.links: list[str] = []
        self.rows: dict[str, str] = {}
        self.pre: list[str] = []
        self._in_pre = False
        self._row: str | None = None
        self.urls: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = {k: v or "" for k, v in attrs}
        for key in ("src", "href", "poster"):
            if key in a:
                self.urls.append(a[key])
        if tag == "img":
            self.imgs.append(a)
        elif tag == "source":
            self.sources.append(a)
        elif tag == "a":
            self.links.append(a.get("href", ""))
        elif tag == "tr" and "data-key" in a:
            self._row = a["data-key"]
        elif tag == "td" and self._row is not None and "data-value" in a:
            self.rows[self._row] = a["data-value"]
        elif tag == "pre":
            self._in_pre = True

    def handle_endtag(self, tag):
        if tag == "pre":
            self._in_pre = False
        elif tag == "tr":
            self._row = None

    def handle_data(self, data):
        if self._in_pre:
            self.pre.append(data)


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def _data(uri: str, mime: str) -> bytes:
    prefix = f"data:{mime};base64,"
    assert uri.startswith(prefix), uri[:40]
    return base64.b64decode(uri[len(prefix):], validate=True)


def _check_common(out: Path, page: _Page, text: str) -> None:
    # Nothing loaded from the network, no links out ("://" cannot occur in base64 data).
    assert "://" not in text
    assert not [u for u in page.urls if u.startswith("//")]
    names = {img["data-file"]: img for img in page.imgs}
    assert set(names) == {"gait.png", "trajectory.png", "margin.png"}
    for name, img in names.items():
        png = _data(img["src"], "image/png")
        assert png == (out / name).read_bytes()
        assert png_size(png) == (int(img["width"]), int(img["height"]))
        assert png_size(png)[0] > 100 and png_size(png)[1] > 100
    metrics = json.loads((out / "metrics.json").read_text())
    assert {k: json.loads(v) for k, v in page.rows.items()} == metrics
    assert "".join(page.pre) == (out / "scenario.toml").read_text()


def test_run_writes_a_self_contained_report(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(SHORT, encoding="utf-8")
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    report = out / REPORT_NAME
    text = report.read_text(encoding="utf-8")
    page = _parse(report)
    _check_common(out, page, text)
    assert page.sources == []  # no video without --video
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


def test_report_from_a_result_and_from_a_directory_agree(tmp_path: Path) -> None:
    result = run_episode(load_scenario(SHORT), progress=False, out_dir=tmp_path / "a")
    first = write_report(result, tmp_path / "a")
    again = write_report(tmp_path / "a")  # from the files only
    assert first == again == tmp_path / "a" / REPORT_NAME
    page = _parse(again)
    _check_common(tmp_path / "a", page, again.read_text(encoding="utf-8"))
    # A result without its files written: the plots are drawn from the log.
    bare = run_episode(load_scenario(SHORT), progress=False)
    elsewhere = write_report(bare, tmp_path / "b")
    imgs = _parse(elsewhere).imgs
    assert len(imgs) == 3
    assert all(png_size(_data(i["src"], "image/png"))[0] > 100 for i in imgs)


@pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="needs mujoco")
def test_report_embeds_the_video(tmp_path: Path) -> None:
    path = tmp_path / "mj.toml"
    path.write_text('duration = 0.6\nsim = "mujoco"\n[mujoco]\nsettle_time = 0.2\n'
                    "region = [-1.0, 1.0, -1.0, 1.0]\n"
                    "[[commands]]\nt = 0.0\nradius = inf\n", encoding="utf-8")
    out = tmp_path / "out"
    assert cli.main(["run", str(path), "--out", str(out), "--video", "--quiet"]) == 0
    report = out / REPORT_NAME
    text = report.read_text(encoding="utf-8")
    page = _parse(report)
    _check_common(out, page, text)
    assert len(page.sources) == 1
    video = _data(page.sources[0]["src"], "video/mp4")
    assert video[4:8] == b"ftyp"  # an MP4 starts with its ftyp box
    assert video == (out / "video.mp4").read_bytes()
    assert "video.mp4" in page.links
