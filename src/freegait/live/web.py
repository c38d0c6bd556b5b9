"""The live session in a browser: a small page over a websocket, served from this package.

``GET /`` serves the page (``static/index.html``; three.js is vendored in ``static/vendor/``, so
nothing is fetched from elsewhere), ``GET /state`` the latest snapshot as JSON, and ``/ws``
is the websocket: the server sends one ``scene`` message (robot, terrain heights, key map)
and then ``state`` messages at ``fps``; the page sends ``{"action": NAME}`` for each key or
button. The simulation runs in its own thread (:meth:`LiveLoop.run`).
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import threading
from collections.abc import Callable
from http import HTTPStatus
from importlib import resources

from websockets.asyncio.server import ServerConnection, serve
from websockets.exceptions import ConnectionClosed
from websockets.http11 import Request, Response

from freegait.errors import ConfigError
from freegait.live.commands import WEB_KEYS
from freegait.live.loop import LiveLoop

_STATIC = resources.files("freegait.live").joinpath("static")
_FILES = {
    "/": ("index.html", "text/html; charset=utf-8"),
    "/app.js": ("app.js", "text/javascript; charset=utf-8"),
    "/three.module.min.js": ("vendor/three.module.min.js", "text/javascript; charset=utf-8"),
    "/OrbitControls.js": ("vendor/OrbitControls.js", "text/javascript; charset=utf-8"),
}


class WebView:
    """Serves a :class:`LiveLoop` to browsers.

    Args:
        loop: the live loop to show and drive.
        host: address to bind (127.0.0.1: this machine only).
        port: TCP port (0: any free port; the bound one is :attr:`port` once serving).
        fps: state messages per second.
    """

    def __init__(self, loop: LiveLoop, host: str = "127.0.0.1", port: int = 8765,
                 fps: float = 20.0) -> None:
        if not isinstance(port, int) or not 0 <= port <= 65535:
            raise ConfigError("--port", f"must be an integer in 0..65535, got {port!r}")
        if not fps > 0:
            raise ConfigError("fps", f"must be > 0, got {fps!r}")
        self.loop, self.host, self.port, self.fps = loop, host, port, float(fps)
        self._clients: set[ServerConnection] = set()
        self._scene = json.dumps({"type": "scene", "keys": WEB_KEYS, **loop.scene()})

    def _http(self, connection: ServerConnection, request: Request) -> Response | None:
        path = request.path.split("?", 1)[0]
        if path == "/ws":
            return None  # the websocket handshake goes on
        if path == "/state":
            return _response(connection, json.dumps(self.loop.snapshot()), "application/json")
        if path == "/favicon.ico":
            return connection.respond(HTTPStatus.NO_CONTENT, "")
        if path not in _FILES:
            return connection.respond(HTTPStatus.NOT_FOUND, "not found\n")
        name, kind = _FILES[path]
        return _response(connection, _STATIC.joinpath(name).read_text(encoding="utf-8"), kind)

    async def _handler(self, ws: ServerConnection) -> None:
        self._clients.add(ws)
        try:
            await ws.send(self._scene)
            async for message in ws:
                await self._receive(ws, message)
        except ConnectionClosed:
            pass
        finally:
            self._clients.discard(ws)

    async def _receive(self, ws: ServerConnection, message: str | bytes) -> None:
        try:
            action = json.loads(message)["action"]
            self.loop.press(action)
        except (ValueError, KeyError, TypeError, ConfigError) as exc:
            await ws.send(json.dumps({"type": "error", "message": str(exc)}))

    async def _broadcast(self) -> None:
        while True:
            if self._clients:
                text = json.dumps({"type": "state", **self.loop.snapshot()})
                for ws in list(self._clients):
                    with contextlib.suppress(ConnectionClosed):
                        await ws.send(text)
            await asyncio.sleep(1.0 / self.fps)

    async def serve(self, stop: asyncio.Event, ready: Callable[[int], None] | None = None) -> None:
        """Serve until ``stop`` is set; ``ready(port)`` is called once listening."""
        async with serve(self._handler, self.host, self.port, process_request=self._http,
                         compression=None) as server:
            self.port = int(next(iter(server.sockets)).getsockname()[1])
            if ready is not None:
                ready(self.port)
            task = asyncio.create_task(self._broadcast())
            try:
                await stop.wait()
            finally:
                task.cancel()


def _response(connection: ServerConnection, body: str, kind: str) -> Response:
    response = connection.respond(HTTPStatus.OK, body)
    del response.headers["Content-Type"]  # websockets' Headers add a value on assignment
    response.headers["Content-Type"] = kind
    response.headers["Cache-Control"] = "no-store"
    return response


def run_web(loop: LiveLoop, host: str, port: int, ready: Callable[[int], None] | None = None,
            stop: threading.Event | None = None) -> None:
    """Run the simulation thread and the web server until ``stop`` is set or Ctrl-C."""
    stop = stop if stop is not None else threading.Event()
    view = WebView(loop, host, port)
    sim = threading.Thread(target=loop.run, args=(stop,), name="freegait-sim", daemon=True)
    sim.start()

    async def main() -> None:
        done = asyncio.Event()

        async def watch() -> None:
            while not stop.is_set():
                await asyncio.sleep(0.05)
            done.set()

        watcher = asyncio.create_task(watch())
        try:
            await view.serve(done, ready)
        finally:
            watcher.cancel()

    try:
        asyncio.run(main())
    finally:
        stop.set()
        sim.join(timeout=5.0)


__all__ = ["WebView", "run_web"]
