"""The scene a viewer draws, for a recording (twin.recording.Tap), so that `twin replay --html` makes the
Meshcat replay from the recording alone: /twin/world/scene once after initialisation (every drawn body's
visual shapes as PyBullet gives them, the links that are posed, the camera), and /twin/world/poses at the
HTML replay's frame rate (the world pose of each link as PyBullet gives it, which bodies are shown, where
the view is centred). RecordedWorld serves them back to twin.viz.replay.HtmlReplay as the world and its
PyBullet client would, so the replayed file is the one `twin run --html` writes.
"""

from __future__ import annotations

from typing import Any

from twin.recording import Tap, fast_text, json_text
from twin.viz.scene import PyBulletScene

SCENE, POSES = "/twin/world/scene", "/twin/world/poses"
FPS = 25.0  # HtmlReplay's default
_NUMBERS = {"type": "array", "items": {"type": "number"}}
SCENE_SCHEMA = {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": "urn:twin:recording:scene",
                "title": "the scene a viewer draws: bodies, their visual shapes, the camera", "type": "object",
                "required": ["v", "type", "every", "camera_view", "bodies", "shapes", "inertial", "links"],
                "properties": {
                    "v": {"const": 1}, "type": {"const": "scene"},
                    "every": {"type": "integer", "minimum": 1, "description": "ticks between /twin/world/poses"},
                    "camera_view": {**_NUMBERS, "description": "the camera, from the view's centre, m"},
                    "bodies": {"type": "object", "additionalProperties": {"type": "integer"},
                               "description": "name -> PyBullet body"},
                    "shapes": {"type": "object", "description": "name -> [link, geometry type, dimensions, "
                                                                 "position, orientation, rgba] of each visual shape"},
                    "inertial": {"type": "object", "description": "name -> [position, orientation] of the base's "
                                                                   "inertial frame in its link frame"},
                    "links": {"type": "array", "description": "[name, link] of every posed link, in the order of "
                                                              "the poses"}}}
POSES_SCHEMA = {"$schema": "https://json-schema.org/draft/2020-12/schema", "$id": "urn:twin:recording:poses",
                "title": "the world pose of every drawn link at a tick", "type": "object",
                "required": ["v", "type", "tick", "time", "target", "links", "visible"],
                "properties": {"v": {"const": 1}, "type": {"const": "poses"},
                               "tick": {"type": "integer", "minimum": 0}, "time": {"type": "number", "minimum": 0},
                               "target": {**_NUMBERS, "description": "the view's centre (world, m)"},
                               "links": {"type": "array", "items": {**_NUMBERS, "minItems": 7, "maxItems": 7},
                                         "description": "x, y, z, qx, qy, qz, qw of each link of the scene message"},
                               "visible": {"type": "object", "additionalProperties": {"type": "boolean"}}}}


class SceneTap(Tap):
    """world: the run's physics participant (a PhysicsTwin: physics, bodies, visible, camera_target,
    camera_view). fps: the HTML replay's frames per simulated second."""

    channels = {SCENE: ("twin.scene", SCENE_SCHEMA), POSES: ("twin.poses", POSES_SCHEMA)}

    def __init__(self, world, fps: float = FPS) -> None:
        self.world, self.fps = world, fps
        self._every = 0
        self._links: list[tuple[int, int]] = []
        self._bodies: list[tuple[int, bool, list[int]]] = []

    def take(self, master, tick: int):
        found = []
        if tick == 0:
            found.append((SCENE, 0, self._scene(master)))
        if tick % self._every == 0:
            found.append((POSES, tick, self._poses(master, tick)))
        return found

    def _scene(self, master) -> str:
        world, client = self.world, self.world.physics.client
        bodies = dict(world.bodies)
        scene = PyBulletScene(client, bodies, world.visible)
        names = {body: name for name, body in bodies.items()}
        # The posed links body by body: the base first where it is drawn, then the others in order
        by_body: dict[int, list[int]] = {}
        for _, body, link in scene.links:
            by_body.setdefault(body, []).append(link)
        self._bodies = [(body, -1 in links, sorted(link for link in links if link != -1))
                        for body, links in by_body.items()]
        self._links = [(body, link) for body, base, indices in self._bodies
                       for link in ([-1] if base else []) + indices]
        self._every = max(1, round(1.0 / master.clock.step / self.fps))
        shapes = {name: [[s[1], s[2], list(s[3]), list(s[5]), list(s[6]), list(s[7])]
                         for s in client.getVisualShapeData(body)] for name, body in bodies.items()}
        inertial = {name: [list(info[3]), list(info[4])] for name, body in bodies.items()
                    for info in [client.getDynamicsInfo(body, -1)]}
        return json_text({"v": 1, "type": "scene", "every": self._every, "camera_view": list(world.camera_view),
                          "bodies": bodies, "shapes": shapes, "inertial": inertial,
                          "links": [[names[body], link] for body, link in self._links]})

    def _poses(self, master, tick: int) -> str:
        client = self.world.physics.client
        links = []
        for body, base, indices in self._bodies:
            if base:
                position, orientation = client.getBasePositionAndOrientation(body)
                links.append([*position, *orientation])
            if indices:  # one call for the body's links (getLinkStates: the same states as getLinkState's)
                links.extend([*state[4], *state[5]] for state in client.getLinkStates(body, indices))
        visible = {name: bool(shown()) for name, shown in self.world.visible.items()}
        return (f'{{"v":1,"type":"poses","tick":{tick},"time":{master.time!r},'
                f'"target":{fast_text([float(x) for x in self.world.camera_target])},"links":{fast_text(links)},'
                f'"visible":{fast_text(visible)}}}')


class RecordedClient:
    """The PyBullet calls twin.viz.scene makes, answered from a recording's scene and current poses."""

    def __init__(self, scene: dict[str, Any]) -> None:
        self.scene = scene
        self._name = {body: name for name, body in scene["bodies"].items()}
        self._at: dict[tuple[int, int], list[float]] = {}

    def pose(self, frame: dict[str, Any]) -> None:
        bodies = self.scene["bodies"]
        self._at = {(bodies[name], link): pose for (name, link), pose in zip(self.scene["links"], frame["links"])}

    def getVisualShapeData(self, body):  # noqa: N802 (PyBullet's names)
        return [(body, link, kind, tuple(dims), b"", tuple(position), tuple(orientation), tuple(rgba))
                for link, kind, dims, position, orientation, rgba in self.scene["shapes"][self._name[body]]]

    def getDynamicsInfo(self, body, link):  # noqa: N802
        position, orientation = self.scene["inertial"][self._name[body]]
        return (None, None, None, tuple(position), tuple(orientation))

    def getBasePositionAndOrientation(self, body):  # noqa: N802
        pose = self._at[(body, -1)]
        return tuple(pose[:3]), tuple(pose[3:])

    def getLinkState(self, body, link):  # noqa: N802
        pose = self._at[(body, link)]
        return (None, None, None, None, tuple(pose[:3]), tuple(pose[3:]))


class RecordedWorld:
    """What HtmlReplay reads of a world (physics.client, bodies, visible, camera_target, camera_view), from a
    recording's scene; pose(frame) moves it to one /twin/world/poses message."""

    def __init__(self, scene: dict[str, Any]) -> None:
        self.client = RecordedClient(scene)
        self.physics = self
        self.bodies = dict(scene["bodies"])
        self.camera_view = tuple(scene["camera_view"])
        self.camera_target: tuple = (0.0, 0.0, 0.0)
        self._visible: dict[str, bool] = {}
        self.visible = {}

    def pose(self, frame: dict[str, Any]) -> None:
        self.client.pose(frame)
        self.camera_target = tuple(frame["target"])
        self._visible = frame["visible"]
        self.visible = {name: (lambda name=name: self._visible[name]) for name in frame["visible"]}
