"""The web view: its HTTP and websocket endpoints, and ``freegait drive --web`` in a real
headless Chromium (Debian's ``chromium``, driven by Playwright with the system browser)."""

from __future__ import annotations

import asyncio
import io
import json
import re
import signal
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from freegait.live.loop import LiveLoop
from freegait.live.session import LiveSession
from freegait.live.web import run_web
from freegait.run import run_episode
from freegait.scenario import load_scenario

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]
#: Bound on any wait [s] (a loaded machine is slow; nothing here asserts a duration).
TIMEOUT_S = 120.0

FLAT = """
sim = "kinematic"
[[commands]]
t = 0.0
stop = true
"""


@pytest.fixture
def server():
    loop = LiveLoop(LiveSession(load_scenario(FLAT)))
    ports: list[int] = []
    stop = threading.Event()
    thread = threading.Thread(target=run_web, args=(loop, "127.0.0.1", 0, ports.append, stop),
                              daemon=True)
    thread.start()
    deadline = time.monotonic() + TIMEOUT_S
    while not ports and time.monotonic() < deadline:
        time.sleep(0.02)
    yield loop, f"127.0.0.1:{ports[0]}"
    stop.set()
    thread.join(TIMEOUT_S)


def _get(url: str) -> tuple[int, str, bytes]:
    try:
        with urllib.request.urlopen(url, timeout=TIMEOUT_S) as r:
            return r.status, r.headers["Content-Type"], r.read()
    except urllib.error.HTTPError as exc:
        return exc.code, "", b""


def test_http_serves_the_page_the_library_and_the_state(server):
    loop, address = server
    status, kind, body = _get(f"http://{address}/")
    assert status == 200 and kind.startswith("text/html") and b"/app.js" in body
    status, kind, body = _get(f"http://{address}/three.module.min.js")
    assert status == 200 and kind.startswith("text/javascript") and b"Three.js" in body[:200]
    status, kind, body = _get(f"http://{address}/state")
    state = json.loads(body)
    assert kind == "application/json" and state["command"] == "stop"
    assert len(state["legs"]) == loop.session.robot.n_legs
    assert _get(f"http://{address}/etc/passwd")[0] == 404


def test_websocket_sends_the_scene_and_takes_actions(server):
    from websockets.asyncio.client import connect

    loop, address = server

    async def talk() -> tuple[dict, dict, dict]:
        async with connect(f"ws://{address}/ws") as ws:
            scene = json.loads(await ws.recv())
            await ws.send(json.dumps({"action": "fly"}))
            while (reply := json.loads(await ws.recv()))["type"] != "error":
                pass
            await ws.send(json.dumps({"action": "forward"}))
            deadline = time.monotonic() + TIMEOUT_S
            while time.monotonic() < deadline:
                state = json.loads(await ws.recv())
                if state["type"] == "state" and state["twist"][0] > 0:
                    return scene, reply, state
            raise AssertionError("the forward action never reached the session")

    scene, reply, state = asyncio.run(talk())
    assert scene["type"] == "scene" and scene["keys"]["w"] == "forward"
    assert scene["leg_names"] == list(loop.session.robot.leg_names)
    assert "fly" in reply["message"]
    assert state["command"].startswith("straight")


def _state(address: str) -> dict:
    return json.loads(_get(f"http://{address}/state")[2])


def _start_drive(record: Path) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen(
        [str(Path(sys.executable).parent / "freegait"), "drive", "--web", "--port", "0",
         "--sim", "kinematic", "--record", str(record)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        # Ctrl-C as from a terminal: a test run started in the background of a script
        # ignores SIGINT, and the child would inherit that.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    assert proc.stderr is not None
    for line in proc.stderr:
        found = re.search(r"http://(127\.0\.0\.1:\d+)/", line)
        if found:
            return proc, found.group(1)
    raise AssertionError(f"freegait drive --web never said where it serves: {proc.wait()}")


def _image(png: bytes) -> np.ndarray:
    import matplotlib.image

    return matplotlib.image.imread(io.BytesIO(png), format="png")[..., :3]


@pytest.mark.skipif(not CHROMIUM.exists(),
                    reason="Debian's chromium is not installed (make test installs it with "
                           "apt-get where apt is available)")
def test_drive_web_in_headless_chromium(tmp_path):
    from playwright.sync_api import sync_playwright

    record = tmp_path / "drive"
    proc, address = _start_drive(record)
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 800, "height": 500})
            page.goto(f"http://{address}/")
            page.wait_for_function("window.freegaitView !== undefined", timeout=TIMEOUT_S * 1e3)
            page.keyboard.down("w")
            deadline = time.monotonic() + TIMEOUT_S
            # Count from when the key's command is in force: on a loaded machine the key
            # press reaches the loop late, and the simulation runs on meanwhile.
            start = _state(address)
            while not start["command"].startswith("straight") and time.monotonic() < deadline:
                time.sleep(0.02)
                start = _state(address)
            # Hold the key for 3 s of simulated time (wall time on a loaded machine varies).
            while _state(address)["t"] - start["t"] < 3.0 and time.monotonic() < deadline:
                time.sleep(0.05)
            page.keyboard.up("w")
            moved = _state(address)
            with_robot = _image(page.screenshot())
            page.evaluate("(() => { const v = window.freegaitView; v.body.visible = false;"
                          " v.legLines.visible = false; v.support.visible = false;"
                          " v.feet.forEach(f => { f.visible = false; }); })()")
            page.wait_for_timeout(300)
            without = _image(page.screenshot())
            browser.close()
    finally:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=TIMEOUT_S)
    assert proc.returncode == 0, err
    assert moved["t"] - start["t"] >= 3.0
    assert moved["distance_m"] - start["distance_m"] >= 0.3
    assert moved["command"].startswith("straight")
    # The robot is on screen: its blue body is in the view, and hiding it changes the picture.
    blue = np.all(np.abs(with_robot - np.array([0x2f, 0x5d, 0x8a]) / 255) < 0.12, axis=-1)
    blue_without = np.all(np.abs(without - np.array([0x2f, 0x5d, 0x8a]) / 255) < 0.12, axis=-1)
    assert blue.sum() > 500 and blue_without.sum() < blue.sum() / 10
    assert np.mean(np.any(np.abs(with_robot - without) > 0.05, axis=-1)) > 0.005
    # The recorded drive replays with freegait run to the same end pose.
    assert "outputs in" in out
    live = np.load(record / "log.npz")["body_xyz"]
    replay = run_episode(load_scenario(record / "scenario.toml"), progress=False)
    assert np.linalg.norm(replay.log.body_xyz[-1] - live[-1]) < 1e-3
