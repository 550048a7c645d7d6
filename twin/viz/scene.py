"""Meshcat objects for the visual shapes of PyBullet bodies, posed from the simulation.

Every link becomes a Meshcat path /twin/<body>/<link> whose transform is the
link's world pose; its shapes hang below it with their fixed visual offsets,
so a frame of the scene is one transform per link.
"""

from __future__ import annotations

from typing import Callable

import meshcat
import meshcat.geometry as g
import meshcat.transformations as tf
import numpy as np

from twin.physics.pybullet import pybullet

ROOT = "twin"
# Meshcat's cylinders stand along y; URDF and PyBullet ones along z.
_Z_TO_Y = tf.rotation_matrix(np.pi / 2, [1, 0, 0])


def _pose(position, orientation) -> np.ndarray:
    x, y, z, w = orientation
    matrix = tf.quaternion_matrix([w, x, y, z])
    matrix[:3, 3] = position
    return matrix


def _material(rgba) -> g.MeshLambertMaterial:
    r, gr, b, a = rgba
    color = (int(r * 255) << 16) | (int(gr * 255) << 8) | int(b * 255)
    return g.MeshLambertMaterial(color=color, opacity=float(a), transparent=a < 1.0)


def _geometries(shape) -> list[tuple[g.Geometry, np.ndarray]]:
    """Meshcat geometries (with a local correction) for one PyBullet visual shape."""
    kind, dims = shape[2], shape[3]
    if kind == pybullet.GEOM_SPHERE:
        return [(g.Sphere(dims[0]), np.eye(4))]
    if kind == pybullet.GEOM_BOX:
        return [(g.Box(list(dims)), np.eye(4))]
    if kind == pybullet.GEOM_CYLINDER:
        return [(g.Cylinder(dims[0], dims[1]), _Z_TO_Y)]
    if kind == pybullet.GEOM_CAPSULE:
        length, radius = dims[0], dims[1]
        ends = [tf.translation_matrix([0, 0, s * length / 2]) for s in (-1, 1)]
        return [(g.Cylinder(length, radius), _Z_TO_Y)] + [(g.Sphere(radius), end) for end in ends]
    return []  # meshes and planes are not drawn


class PyBulletScene:
    """client: the PyBullet client. bodies: name -> body id. visible: optional name -> callable telling
    whether the body is shown right now (e.g. a target that comes and goes)."""

    def __init__(self, client, bodies: dict[str, int], visible: dict[str, Callable[[], bool]] | None = None) -> None:
        self.client, self.bodies, self.visible = client, dict(bodies), dict(visible or {})
        self.links: list[tuple[str, int, int]] = []  # (path, body, link)
        self._shown: dict[str, bool] = {}  # what the viewer was last told
        self._shapes: list[tuple[str, g.Geometry, g.Material, np.ndarray]] = []
        for name, body in self.bodies.items():
            seen = set()
            for i, shape in enumerate(client.getVisualShapeData(body)):
                link = shape[1]
                path = f"{ROOT}/{name}/{link + 1}"
                if link not in seen:
                    seen.add(link)
                    self.links.append((path, body, link))
                offset = _pose(shape[5], shape[6])
                for j, (geometry, correction) in enumerate(_geometries(shape)):
                    self._shapes.append((f"{path}/{i}_{j}", geometry, _material(shape[7]), offset @ correction))

    def draw(self, vis: meshcat.Visualizer) -> None:
        """Creates every object (once); poses come from update()."""
        for path, geometry, material, offset in self._shapes:
            vis[path].set_object(geometry, material)
            vis[path].set_transform(offset)

    def poses(self) -> dict[str, np.ndarray]:
        """World pose of every drawn link's frame."""
        poses = {}
        for path, body, link in self.links:
            if link == -1:
                position, orientation = self.client.getBasePositionAndOrientation(body)
                inertial = self.client.getDynamicsInfo(body, -1)
                com_in_link = _pose(inertial[3], inertial[4])
                poses[path] = _pose(position, orientation) @ np.linalg.inv(com_in_link)
            else:
                state = self.client.getLinkState(body, link)
                poses[path] = _pose(state[4], state[5])
        return poses

    def visibility(self) -> dict[str, bool]:
        return {f"{ROOT}/{name}": bool(shown()) for name, shown in self.visible.items()}

    def update(self, vis: meshcat.Visualizer, target) -> None:
        vis[ROOT].set_transform(centre(target))
        for path, pose in self.poses().items():
            vis[path].set_transform(pose)
        # Only changes: Meshcat's server keeps every property it is sent and replays them all to each new
        # browser, so resending visibility every frame would grow that list without bound.
        for path, shown in self.visibility().items():
            if self._shown.get(path) != shown:
                self._shown[path] = shown
                vis[path].set_property("visible", shown)


def centre(target) -> np.ndarray:
    """The transform of the twin's root that puts `target` (world, z up) at the viewer's origin.

    Meshcat's orbit controls always look at the viewer's origin, so the
    scene is shifted instead of the camera; following a moving robot is
    moving this transform.
    """
    return tf.translation_matrix(-np.asarray(target, dtype=float))


def frame_camera(vis: meshcat.Visualizer, offset) -> None:
    """Puts the camera at `offset` (world axes, z up) from the viewer's origin; the twin's floor replaces
    the viewer's grid and axes, which would cut through the scene at the origin."""
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    dx, dy, dz = offset
    # The camera's position is in Meshcat's y-up frame under /Cameras/default/rotated.
    vis["/Cameras/default/rotated/<object>"].set_property("position", [dx, dz, -dy])
