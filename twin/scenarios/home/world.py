"""The physics twin of the home: the service robot on its CAN wheel drivers, the flat, its objects, the person.

Manipulation is abstracted: an object within reach is picked by attaching
it to the robot's tray, and placed by putting it on the floor in front of
the robot. The person keeps a delivered object for a while (return_after_s)
and then puts it back where it belongs.

Inputs: command_frames and safe_torque_off (from the policy); pick (object
to pick up, -1 for none) and place (put the held object down).
Outputs: pose_x, pose_y, pose_yaw (localisation), room, near_user, holding
(-1 for nothing), placed_object (the object put down this step, -1 for
none), collision (the bumper stopped the robot this step), joint_frames.
"""

from __future__ import annotations

import math
from typing import Any

import robots
from twin.can.joints import WHEEL_SPEED
from twin.clock import Clock
from twin.participant import Values
from twin.people.body import PersonBody
from twin.physics.pybullet import Physics, pybullet
from twin.robots.mobile import CAN_JOINTS, MAX_WHEEL_SPEED, MobileBase
from twin.scenarios.home.config import HomeConfig
from twin.scenarios.home.flat import HomeMap
from twin.scenarios.physics_twin import PhysicsTwin
from twin.scenarios.user_behaviour import OBJECTS

OBJECT_RGBA = ((0.9, 0.2, 0.2, 1.0), (0.2, 0.5, 0.9, 1.0), (0.15, 0.15, 0.15, 1.0), (0.95, 0.85, 0.2, 1.0))
TRAY = (0.05, 0.0, 0.99)  # where a held object rides, in the base frame
RETURN_AFTER_S = 5.0


def _box(client, box, collides=True) -> int:
    half = [(box.x1 - box.x0) / 2, (box.y1 - box.y0) / 2, box.height / 2]
    shape = client.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half) if collides else -1
    visual = client.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, rgbaColor=list(box.rgba))
    return client.createMultiBody(0.0, shape, visual, [(box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2, box.height / 2])


class HomeWorld(PhysicsTwin):
    """config: the run's HomeConfig."""


    def __init__(self, name: str, config: HomeConfig, can: dict[str, Any], session=None) -> None:
        super().__init__(name, config, can, session)
        self.map = HomeMap()
        self.holding = -1
        self._returns: dict[int, float] = {}

    @property
    def bodies(self) -> dict[str, int]:
        return {"floor": self.floor, **{f"wall{i}": b for i, b in enumerate(self.walls)},
                **{f"furniture{i}": b for i, b in enumerate(self.furniture)},
                **{name: b for name, b in zip(OBJECTS, self.objects)}, "person": self.person.body,
                "robot": self.base.body}

    camera_target = (5.0, 4.0, 0.0)
    camera_view = (0.0, -6.5, 10.0)

    def initialize(self, clock: Clock) -> Values:
        c = self.config
        self._clock = clock
        self.physics = Physics(clock.step / c.physics_substeps)
        client = self.physics.client
        self.floor = self.physics.add_plane(half_size=(5.2, 4.2), rgba=(0.82, 0.78, 0.7, 1.0), center=(5.0, 4.0))
        self.walls = [_box(client, w) for w in self.map.walls]
        self.furniture = [_box(client, f) for f in self.map.furniture]
        self.objects = []
        for (x, y, z), rgba in zip(self.map.spots, OBJECT_RGBA):
            shape = client.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.05, 0.05, 0.06])
            visual = client.createVisualShape(pybullet.GEOM_BOX, halfExtents=[0.05, 0.05, 0.06], rgbaColor=list(rgba))
            self.objects.append(client.createMultiBody(0.0, shape, visual, [x, y, z + 0.06]))
        ux, uy = self.map.user
        self.person = PersonBody(self.physics, 0.25, rgba=(0.7, 0.3, 0.45, 1.0))
        self.person.place(ux, uy, math.atan2(2.0 - uy, 5.0 - ux))
        x, y, yaw = self.map.start
        self.base = MobileBase(self.physics, x, y, yaw)
        self.base.fixtures = self.walls + self.furniture + [self.person.body]
        self.drivers = self._join_bus(robots.path("mobile_base.dbc"), CAN_JOINTS, [MAX_WHEEL_SPEED] * 2, WHEEL_SPEED)
        self.holding, self._returns = -1, {}
        return self._outputs(self._report_wheels(0), collision=False, placed=-1)

    def step(self, tick: int, inputs: Values) -> Values:
        c = self.config
        bumped = self.base.drive(self._receive_commands(tick, inputs), self._clock.step, c.physics_substeps)
        placed = self._manipulate(int(inputs.get("pick", -1)), bool(inputs.get("place", False)), self._clock.time(tick))
        self._carry()
        return self._outputs(self._report_wheels(tick + 1), collision=bumped, placed=placed)

    def _object_position(self, o: int):
        return self.physics.client.getBasePositionAndOrientation(self.objects[o])[0]

    def _manipulate(self, pick: int, place: bool, now: float) -> int:
        """Attaches an object within reach, or puts the held one down; returns the object put down."""
        x, y, yaw = self.base.pose
        if pick >= 0 and self.holding < 0 and 0 <= pick < len(self.objects) and pick not in self._returns:
            ox, oy, _ = self._object_position(pick)
            if math.hypot(ox - x, oy - y) <= self.config.reach:
                self.holding = pick
        if place and self.holding >= 0:
            placed, self.holding = self.holding, -1
            front = [x + 0.45 * math.cos(yaw), y + 0.45 * math.sin(yaw), 0.06]
            self.physics.client.resetBasePositionAndOrientation(self.objects[placed], front, [0, 0, 0, 1])
            self._returns[placed] = now + RETURN_AFTER_S
            return placed
        for o, due in list(self._returns.items()):
            if now >= due:  # the person has put it back
                sx, sy, sz = self.map.spots[o]
                self.physics.client.resetBasePositionAndOrientation(self.objects[o], [sx, sy, sz + 0.06], [0, 0, 0, 1])
                del self._returns[o]
        return -1

    def _carry(self) -> None:
        if self.holding < 0:
            return
        x, y, yaw = self.base.pose
        c, s = math.cos(yaw), math.sin(yaw)
        position = [x + c * TRAY[0] - s * TRAY[1], y + s * TRAY[0] + c * TRAY[1], TRAY[2] + 0.06]
        self.physics.client.resetBasePositionAndOrientation(self.objects[self.holding], position,
                                                            self.physics.client.getQuaternionFromEuler([0, 0, yaw]))

    def _report_wheels(self, tick: int) -> int:
        return self.drivers.send_state(tick, self._clock.time(tick), self.base.wheel_angle, self.base.wheel_speed)

    def _outputs(self, frames: int, collision: bool, placed: int) -> Values:
        x, y, yaw = self.base.pose
        ux, uy = self.map.user
        return {"pose_x": float(x), "pose_y": float(y), "pose_yaw": float(yaw), "room": self.map.room_of(x, y),
                "near_user": math.hypot(x - ux, y - uy) <= self.config.near_user, "holding": self.holding,
                "placed_object": placed, "collision": bool(collision), "joint_frames": frames}
