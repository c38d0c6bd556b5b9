"""The desktop viewer: its key mapping and overlays as units, and a short drive in MuJoCo's
viewer under Xvfb (Debian's ``xvfb``) when it is installed."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import textwrap

import pytest

from freegait.live.commands import ACTIONS
from freegait.live.loop import LiveLoop
from freegait.live.session import LiveSession
from freegait.scenario import load_scenario

pytest.importorskip("mujoco", reason="the desktop viewer is MuJoCo's")
from freegait.live.desktop import KeyHandler, desktop_keys, phase_strip, readouts

FLAT = """
sim = "kinematic"
[[commands]]
t = 0.0
stop = true
"""


def test_every_action_has_a_desktop_key_and_arrows_drive():
    import glfw

    keys = desktop_keys()
    assert set(keys.values()) == set(ACTIONS)
    assert keys[glfw.KEY_UP] == "forward" and keys[glfw.KEY_DOWN] == "back"
    assert keys[glfw.KEY_LEFT] == "left" and keys[glfw.KEY_RIGHT] == "right"
    # MuJoCo's viewer uses letters, digits and space for its own switches: none of those.
    assert not any(32 <= code < 127 for code in keys)


def test_key_handler_drives_the_loop():
    import glfw

    loop = LiveLoop(LiveSession(load_scenario(FLAT)))
    handler = KeyHandler(loop)
    handler(glfw.KEY_UP)
    handler(glfw.KEY_HOME)  # faster
    handler(ord("W"))  # a viewer key: ignored here
    loop.advance()
    assert loop.source.forward == 1.0 and loop.source.level == 0.75
    handler(glfw.KEY_F9)
    assert not loop.advance() and loop.paused


def test_phase_strip_and_readouts():
    history = [(0.0, [True, False]), (1.0, [False, True]), (2.0, [True, True])]
    strip = phase_strip(history, ["L1", "R1"], now=2.9)
    rows = strip.splitlines()
    assert len(rows) == 2 and rows[0].startswith("L1 ") and len(rows[0]) == 3 + 30
    # Oldest left: at 0.0 s L1 supports, R1 swings; from 2.0 s both support.
    assert rows[0][3] == "#" and rows[1][3] == "." and rows[0][-1] == rows[1][-1] == "#"
    loop = LiveLoop(LiveSession(load_scenario(FLAT)))
    loop.advance()
    labels, values = readouts(loop.snapshot())
    assert labels.count("\n") == values.count("\n")
    assert "stop" in values and "% of the limits" in values


@pytest.mark.skipif(shutil.which("Xvfb") is None,
                    reason="Debian's xvfb is not installed (make test installs it with apt-get "
                           "where apt is available)")
def test_viewer_under_xvfb(tmp_path):
    # -displayfd: Xvfb picks a free display and writes its number to stdout.
    xvfb = subprocess.Popen(["Xvfb", "-displayfd", "1", "-screen", "0", "800x600x24",
                             "-nolisten", "tcp"], stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)
    try:
        assert xvfb.stdout is not None
        display = f":{xvfb.stdout.readline().strip()}"
        script = textwrap.dedent(f"""
            from freegait.live.desktop import run_desktop
            from freegait.live.loop import LiveLoop
            from freegait.live.session import LiveSession
            from freegait.scenario import load_scenario
            loop = LiveLoop(LiveSession(load_scenario({FLAT!r})))
            loop.press("forward")
            run_desktop(loop, max_ticks=40)
            print("ticks", loop.session.ticks, "distance", loop.snapshot()["distance_m"])
        """)
        env = {**os.environ, "DISPLAY": display, "MUJOCO_GL": "glfw"}
        done = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                              text=True, timeout=300)
    finally:
        xvfb.terminate()
        xvfb.wait(timeout=30)
    assert done.returncode == 0, done.stderr[-2000:]
    ticks, distance = done.stdout.split()[1], float(done.stdout.split()[3])
    assert ticks == "40" and distance > 0.0

