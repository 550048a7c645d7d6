"""A self-contained HTML replay of a run: Meshcat's viewer, the scene and its animation in one file."""

from __future__ import annotations

from pathlib import Path

import meshcat
import meshcat.animation
import umsgpack
from meshcat.servers.tree import SceneTree, find_node, walk
from meshcat.servers.zmqserver import VIEWER_ROOT, create_command

from twin.master import Master, Observer
from twin.viz.scene import ROOT, PyBulletScene, centre, frame_camera


class RecordingWindow:
    """Stands in for Meshcat's server connection: keeps the scene tree instead of serving it.

    It applies commands to the tree exactly as meshcat-server does, so the
    file it writes is what `Visualizer.static_html()` would return.
    """

    def __init__(self) -> None:
        self.tree = SceneTree()

    def send(self, command) -> None:
        data = command.lower()
        packed = umsgpack.packb(data)
        path = [part for part in data["path"].split("/") if part] if "path" in data else []
        node = find_node(self.tree, path)
        kind = data["type"]
        if kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed
        elif kind == "delete" and path:
            find_node(self.tree, path[:-1]).pop(path[-1], None)

    def html(self) -> str:
        commands = "".join(
            create_command(blob)
            for node in walk(self.tree)
            for blob in [node.object, *node.properties, node.transform, node.animation]
            if blob is not None
        )
        viewer = (Path(VIEWER_ROOT) / "main.min.js").read_text()
        return (
            "<!DOCTYPE html>\n<html><head><meta charset=utf-8><title>twin replay</title>"
            "<style>body{margin:0}#meshcat-pane{width:100vw;height:100vh;overflow:hidden}</style></head>"
            f"<body><div id=\"meshcat-pane\"></div><script>{viewer}</script><script>"
            f"var viewer = new MeshCat.Viewer(document.getElementById('meshcat-pane'));{commands}</script>"
            "</body></html>\n"
        )


class HtmlReplay(Observer):
    """Records the run as a Meshcat animation and writes it to `path` when the run stops.

    fps: animation frames per simulated second (every tick when the control rate is lower).
    """

    def __init__(self, robot, path: Path, fps: float = 25.0) -> None:
        self.robot, self.path, self.fps = robot, Path(path), fps
        self._window = RecordingWindow()
        self.vis = meshcat.Visualizer(window=self._window)
        self._animation: meshcat.animation.Animation | None = None
        self._scene: PyBulletScene | None = None
        self._every = 1
        self._frame = 0

    def on_start(self, master: Master) -> None:
        self._scene = PyBulletScene(self.robot.physics.client, self.robot.bodies, self.robot.visible)
        self._scene.draw(self.vis)
        frame_camera(self.vis, self.robot.camera_view)
        self._scene.update(self.vis, self.robot.camera_target)
        control_rate = 1.0 / master.clock.step
        self._every = max(1, round(control_rate / self.fps))
        self._animation = meshcat.animation.Animation(default_framerate=control_rate / self._every)
        self._record()

    def on_tick(self, master: Master, tick: int) -> None:
        if tick % self._every == 0:
            self._record()

    def _record(self) -> None:
        with self._animation.at_frame(self.vis, self._frame) as frame:
            frame[ROOT].set_transform(centre(self.robot.camera_target))
            for path, pose in self._scene.poses().items():
                frame[path].set_transform(pose)
            for path, shown in self._scene.visibility().items():
                frame[path].set_property("visible", "boolean", shown)
        self._frame += 1

    def on_stop(self, master: Master) -> None:
        if self._animation is None:
            return
        self.vis.set_animation(self._animation, play=True, repetitions=1)
        self.path.write_text(self._window.html())
