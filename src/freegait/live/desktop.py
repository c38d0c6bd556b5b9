"""The live session in MuJoCo's own viewer (``mujoco.viewer.launch_passive``), on a desktop.

The viewer shows a :class:`~freegait.live.scene.PosedModel` posed from the session's ground
truth after every tick (so it works the same for both simulators and across resets), with
the support polygon drawn as green capsules and the readouts as text overlays. Keys reach
:class:`~freegait.live.loop.LiveLoop` through the viewer's key callback; MuJoCo's viewer
binds most letters, digits and punctuation to its own rendering switches, so driving uses
the arrows, the keypad, the navigation block and F8-F10 (:func:`desktop_keys`).
"""

from __future__ import annotations

import threading
import time
from typing import Any

import numpy as np

from freegait.live.loop import IDLE_S, LiveLoop

#: Wall time [s] between two redraws of the viewer.
FRAME_S = 1.0 / 30.0
#: Span [s] and resolution [s] of the text phase strip.
PHASE_SPAN_S, PHASE_STEP_S = 3.0, 0.1

_SUPPORT_RGBA = np.array([0.10, 0.80, 0.20, 1.0], dtype=np.float32)


def desktop_keys() -> dict[int, str]:
    """GLFW key codes -> live actions (keys MuJoCo's viewer leaves free)."""
    import glfw

    return {
        glfw.KEY_UP: "forward", glfw.KEY_KP_8: "forward",
        glfw.KEY_DOWN: "back", glfw.KEY_KP_2: "back",
        glfw.KEY_LEFT: "left", glfw.KEY_KP_4: "left",
        glfw.KEY_RIGHT: "right", glfw.KEY_KP_6: "right",
        glfw.KEY_INSERT: "crab_left", glfw.KEY_KP_7: "crab_left",
        glfw.KEY_PAGE_UP: "crab_right", glfw.KEY_KP_9: "crab_right",
        glfw.KEY_DELETE: "spot_left", glfw.KEY_KP_1: "spot_left",
        glfw.KEY_PAGE_DOWN: "spot_right", glfw.KEY_KP_3: "spot_right",
        glfw.KEY_HOME: "faster", glfw.KEY_KP_ADD: "faster",
        glfw.KEY_END: "slower", glfw.KEY_KP_SUBTRACT: "slower",
        glfw.KEY_ENTER: "stop", glfw.KEY_KP_5: "stop",
        glfw.KEY_F8: "reset", glfw.KEY_F9: "pause", glfw.KEY_KP_0: "pause",
        glfw.KEY_F10: "step", glfw.KEY_KP_DECIMAL: "step",
    }


class KeyHandler:
    """The viewer's key callback: maps a key code to an action and queues it."""

    def __init__(self, loop: LiveLoop, keys: dict[int, str] | None = None) -> None:
        self.loop = loop
        self.keys = keys if keys is not None else desktop_keys()

    def __call__(self, keycode: int) -> None:
        action = self.keys.get(keycode)
        if action is not None:
            self.loop.press(action)


def phase_strip(history: list[tuple[float, list[bool]]], names: list[str], now: float) -> str:
    """Text rows, one per leg: ``#`` support, ``.`` swing, oldest left, one char per 0.1 s."""
    n = round(PHASE_SPAN_S / PHASE_STEP_S)
    rows = []
    for i, name in enumerate(names):
        cells = []
        for k in range(n):
            t = now - (n - 1 - k) * PHASE_STEP_S
            past = [s for ts, s in history if ts <= t + 1e-9]
            cells.append(" " if not past else ("#" if past[-1][i] else "."))
        rows.append(f"{name} {''.join(cells)}")
    return "\n".join(rows)


def readouts(snapshot: dict[str, Any]) -> tuple[str, str]:
    """The overlay's two columns: labels and values."""
    vx, vy, wz = snapshot["twist"]
    margin = snapshot["margin_m"]
    status = "FALLEN" if snapshot["fallen"] else ("STALLED" if snapshot["stalled"] else "ok")
    if snapshot["paused"]:
        status += ", paused"
    labels = "time\ncommand\ntwist\nlevel\nspeed\nmargin\nfalls\nstatus"
    values = "\n".join([
        f"{snapshot['t']:.2f} s" + (" (behind real time)" if snapshot["lagging"] else ""),
        snapshot["command"],
        f"vx {vx:.2f}  vy {vy:.2f} m/s  wz {wz:.2f} rad/s",
        f"{round(100 * snapshot['level'])} % of the limits",
        f"{snapshot['speed_mps']:.3f} m/s",
        "no support" if margin is None else f"{1000 * margin:.0f} mm",
        str(snapshot["falls"]),
        status,
    ])
    return labels, values


def _draw_support(scn: Any, corners: list[list[float]], lift: float) -> None:
    import mujoco

    scn.ngeom = 0
    pts = np.asarray(corners, dtype=float).reshape(-1, 3)
    for i in range(len(pts) if len(pts) > 2 else 0):
        a, b = pts[i] + [0, 0, lift], pts[(i + 1) % len(pts)] + [0, 0, lift]
        if scn.ngeom >= scn.maxgeom:
            break
        g = scn.geoms[scn.ngeom]
        mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_CAPSULE, np.zeros(3), np.zeros(3),
                            np.eye(3).ravel(), _SUPPORT_RGBA)
        mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_CAPSULE, 0.004, a, b)
        scn.ngeom += 1


def run_desktop(loop: LiveLoop, stop: threading.Event | None = None,
                max_ticks: int | None = None) -> None:
    """Drive in MuJoCo's viewer until it is closed, ``stop`` is set or ``max_ticks`` ran."""
    import mujoco
    import mujoco.viewer

    from freegait.live.scene import PosedModel

    session = loop.session
    region = session.scenario.mujoco.region
    posed = PosedModel(session.robot, session.terrain, region,
                       lift=0.0 if session.scenario.sim == "mujoco" else None)
    posed.pose(session.truth)
    stop = stop if stop is not None else threading.Event()
    names = list(session.robot.leg_names)
    before = set(threading.enumerate())
    try:
        with mujoco.viewer.launch_passive(posed.model, posed.data,
                                          key_callback=KeyHandler(loop)) as viewer:
            _drive(viewer, loop, posed, stop, max_ticks, names)
    finally:
        # The viewer's render thread is a daemon: let it finish before the interpreter
        # exits, or it may be torn down while drawing (a crash at exit).
        for thread in set(threading.enumerate()) - before:
            thread.join(timeout=5.0)


def _drive(viewer: Any, loop: LiveLoop, posed: Any, stop: threading.Event,
           max_ticks: int | None, names: list[str]) -> None:
    import mujoco

    session = loop.session
    history: list[tuple[float, list[bool]]] = []
    viewer.cam.type = mujoco.mjtCamera.mjCAMERA_TRACKING
    viewer.cam.trackbodyid = posed.model.body("torso").id
    viewer.cam.distance = 3.5 * session.robot.characteristic_length + 0.5
    loop.pacer.anchor(session.time)
    ticks, last_frame = 0, 0.0
    while viewer.is_running() and not stop.is_set() and (max_ticks is None
                                                           or ticks < max_ticks):
        stepped = loop.advance()
        ticks += int(stepped)
        if time.monotonic() - last_frame >= FRAME_S or not stepped:
            snap = loop.snapshot()
            history.append((snap["t"], snap["stance"]))
            history[:] = [h for h in history if snap["t"] - h[0] <= PHASE_SPAN_S + 0.2
                          and h[0] <= snap["t"]]
            with viewer.lock():
                posed.pose(session.truth)
                _draw_support(viewer.user_scn, snap["support"], posed.lift)
            labels, values = readouts(snap)
            viewer.set_texts([
                (None, mujoco.mjtGridPos.mjGRID_TOPLEFT, labels, values),
                (None, mujoco.mjtGridPos.mjGRID_BOTTOMLEFT, "phases",
                 phase_strip(history, names, snap["t"])),
            ])
            viewer.sync()
            last_frame = time.monotonic()
        if stepped and not loop.paused:
            loop.pacer.wait(session.time)
        else:
            time.sleep(IDLE_S)
            loop.pacer.anchor(session.time)
