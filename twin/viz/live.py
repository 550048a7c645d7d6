"""A live Meshcat view of a running twin, updated from the PyBullet state."""

from __future__ import annotations

import time
from typing import Callable

import meshcat

from twin.master import Master, Observer
from twin.viz.scene import PyBulletScene, frame_camera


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
        # Meshcat's server binds 127.0.0.1 (ZeroMQ and HTTP) by default.
        self.vis = meshcat.Visualizer()
        self.vis.delete()
        self._scene = PyBulletScene(self.robot.physics.client, self.robot.bodies, self.robot.visible)
        self._scene.draw(self.vis)
        frame_camera(self.vis, self.robot.camera_target)
        self._scene.update(self.vis)
        if self.on_url:
            self.on_url(self.vis.url())

    def on_tick(self, master: Master, tick: int) -> None:
        now = time.perf_counter()
        if now - self._last >= self.period:
            self._last = now
            self._scene.update(self.vis)

    def on_stop(self, master: Master) -> None:
        pass  # the server lives until the process exits, so a browser can still look at the last frame
