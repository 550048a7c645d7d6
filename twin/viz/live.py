"""A live Meshcat view of a running twin, updated from the PyBullet state."""

from __future__ import annotations

import asyncio
import threading
import time
from typing import Callable

import meshcat
from meshcat.servers.zmqserver import ZMQWebSocketBridge

from twin.master import Master, Observer
from twin.viz.scene import PyBulletScene, frame_camera


class _LoopbackBridge(ZMQWebSocketBridge):
    """Meshcat's server with its web server, too, on its host alone (Meshcat's own listens on every address)."""

    def make_app(self):
        app = super().make_app()
        listen = app.listen
        app.listen = lambda port, **kwargs: listen(port, address=self.host, **kwargs)
        return app


def serve_meshcat(host: str = "127.0.0.1") -> str:
    """Starts Meshcat's ZeroMQ-to-WebSocket server on `host` in a thread of this process, so it
    ends with the process however that ends; returns its ZeroMQ URL."""
    started = threading.Event()
    urls: dict[str, str] = {}

    def run() -> None:
        asyncio.set_event_loop(asyncio.new_event_loop())
        bridge = _LoopbackBridge(host=host)
        urls["zmq"] = bridge.zmq_url
        started.set()
        bridge.run()

    threading.Thread(target=run, name="meshcat-server", daemon=True).start()
    if not started.wait(10.0):
        raise RuntimeError("the Meshcat server did not start")
    return urls["zmq"]


class LiveView(Observer):
    """robot: the in-process physics participant (its .physics and .bodies are drawn).

    fps: at most this many scene updates per wall-clock second. on_url: told the viewer's URL.
    """

    def __init__(self, robot, fps: float = 30.0, on_url: Callable[[str], None] | None = None) -> None:
        self.robot, self.period, self.on_url = robot, 1.0 / fps, on_url
        self.vis: meshcat.Visualizer | None = None
        self._scene: PyBulletScene | None = None
        self._last = 0.0

    def on_start(self, master: Master) -> None:
        self.vis = meshcat.Visualizer(zmq_url=serve_meshcat())
        self.vis.delete()
        self._scene = PyBulletScene(self.robot.physics.client, self.robot.bodies, self.robot.visible)
        self._scene.draw(self.vis)
        frame_camera(self.vis, self.robot.camera_view)
        self._scene.update(self.vis, self.robot.camera_target)
        if self.on_url:
            self.on_url(self.vis.url())

    def on_tick(self, master: Master, tick: int) -> None:
        now = time.perf_counter()
        if now - self._last >= self.period:
            self._last = now
            self._scene.update(self.vis, self.robot.camera_target)

    def on_stop(self, master: Master) -> None:
        # The last frame drawn stays up (the server lives on); the world's physics is closed by now.
        if self._scene is not None and self.robot.physics is not None:
            self._scene.update(self.vis, self.robot.camera_target)
