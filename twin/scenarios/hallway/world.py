"""The physics twin of the hallway: the mobile robot on its CAN wheel drivers, its sensors, the people.

Inputs: each person's x, y, heading, present and gesture (from the FMU, as
person<i>.<field>); command_frames and safe_torque_off (from the policy);
sound (the sound the policy asks the speaker to play).
Outputs: pose_x, pose_y, pose_yaw, speed (ground truth, for the people);
keypoints (5 x 25 x 4 BODY_25 rows of pixel_x, pixel_y, point_z, score,
flattened), blocked_path and obstacle_ahead (from the LiDAR); collision (the
bumper touched something this step), person_contact (it was a person);
sound_started and speaking (the speaker); joint_frames (encoder frames sent).
"""

from __future__ import annotations

from typing import Any

import numpy as np

import robots
from twin.can.joints import WHEEL_SPEED
from twin.clock import Clock
from twin.participant import Values
from twin.people.body import PersonBody
from twin.people.skeleton import keypoints
from twin.physics.pybullet import Physics
from twin.robots.mobile import BASE_RADIUS, CAN_JOINTS, MAX_WHEEL_SPEED, MobileBase
from twin.scenarios.hallway import corridor
from twin.scenarios.hallway.config import HallwayConfig
from twin.scenarios.physics_twin import PhysicsTwin
from twin.sensors.camera import KeypointDetector, PinholeCamera
from twin.sensors.lidar import Lidar, blocked_path

MAX_PEOPLE = 5
SOUND_DURATION_S = 1.2
PERSON_FIELDS = ("x", "y", "heading", "present", "gesture")


class HallwayWorld(PhysicsTwin):
    """config: the run's HallwayConfig."""


    def __init__(self, name: str, config: HallwayConfig, can: dict[str, Any], session=None) -> None:
        super().__init__(name, config, can, session)
        self.base: MobileBase | None = None
        self.people: list[PersonBody] = []
        self.sounds_dropped = 0
        self._speaking_left = 0.0
        self._touching = False

    @property
    def bodies(self) -> dict[str, int]:
        """Bodies to draw, by name."""
        return {**self.corridor.bodies(), "robot": self.base.body,
                **{f"person{i}": p.body for i, p in enumerate(self.people)}}

    @property
    def visible(self):
        """People come and go."""
        return {f"person{i}": (lambda i=i: bool(self._people[i]["present"])) for i in range(len(self.people))}

    @property
    def camera_target(self):
        """The viewer follows the robot down the corridor."""
        return (self.base.pose[0] + 1.2, 0.0, 0.8) if self.base else (0.0, 0.0, 0.8)

    # Steep enough to look over the end wall behind the robot at its start.
    camera_view = (-2.0, -0.7, 4.0)

    def initialize(self, clock: Clock) -> Values:
        c = self.config
        self._clock = clock
        self.physics = Physics(clock.step / c.physics_substeps)
        self.corridor = corridor.build(self.physics, c)
        self.base = MobileBase(self.physics, c.start_x, 0.0, 0.0)
        self.people = [PersonBody(self.physics, c.body_radius, rgba=PersonBody.colour(i)) for i in range(MAX_PEOPLE)]
        self.base.fixtures = self.corridor.walls
        self.base.movers = [p.body for p in self.people]
        self.lidar = Lidar(self.physics.client, c.lidar_rays, c.lidar_fov, c.lidar_range)
        camera = PinholeCamera(c.camera_width, c.camera_height, c.fx, c.fy, c.cx, c.cy)
        # Its own stream, so that the detector's noise is the same wherever the other participants run.
        self.detector = KeypointDetector(camera, self.physics.client, np.random.default_rng([c.seed, 2]),
                                         noise=c.keypoint_noise)
        self.drivers = self._join_bus(robots.path("mobile_base.dbc"), CAN_JOINTS, [MAX_WHEEL_SPEED] * 2, WHEEL_SPEED)
        self._people = [dict(x=0.0, y=0.0, heading=0.0, present=False, gesture=0) for _ in range(MAX_PEOPLE)]
        frames = self._report_wheels(0)
        return self._outputs(frames, collision=False, contact=False, sound=0)

    def step(self, tick: int, inputs: Values) -> Values:
        c = self.config
        self._place_people(inputs)
        bumped = self.base.drive(self._receive_commands(tick, inputs), self._clock.step, c.physics_substeps)
        touching = self._touches_person()
        contact = touching and not self._touching
        self._touching = touching
        sound = self._speak(int(inputs.get("sound", 0)))
        frames = self._report_wheels(tick + 1)
        return self._outputs(frames, collision=bumped or contact, contact=contact, sound=sound)

    def terminate(self) -> dict[str, Any]:
        return {**super().terminate(), "sounds_dropped": self.sounds_dropped}

    def _place_people(self, inputs: Values) -> None:
        for i, body in enumerate(self.people):
            person = {f: inputs.get(f"person{i}.{f}", self._people[i][f]) for f in PERSON_FIELDS}
            self._people[i] = person
            body.place(person["x"], person["y"], person["heading"], bool(person["present"]), bool(person["gesture"]))

    def _touches_person(self) -> bool:
        client = self.physics.client
        return any(client.getClosestPoints(self.base.body, p.body, 0.0) for p, state in zip(self.people, self._people)
                   if state["present"])

    def _speak(self, requested: int) -> int:
        """Starts the requested sound unless one is still playing; returns the sound started this step."""
        self._speaking_left = max(0.0, self._speaking_left - self._clock.step)
        if requested == 0:
            return 0
        if self._speaking_left > 0.0:
            self.sounds_dropped += 1
            return 0
        self._speaking_left = SOUND_DURATION_S
        return requested

    def _report_wheels(self, tick: int) -> int:
        return self.drivers.send_state(tick, self._clock.time(tick), self.base.wheel_angle, self.base.wheel_speed)

    def _outputs(self, frames: int, collision: bool, contact: bool, sound: int) -> Values:
        c = self.config
        x, y, yaw = self.base.pose
        ranges = self.lidar.scan(x, y, yaw)
        forward = ranges * np.cos(self.lidar.angles)
        lane = (np.abs(ranges * np.sin(self.lidar.angles)) < BASE_RADIUS + c.blocked_margin) & (forward > BASE_RADIUS)
        ahead = float(np.min(forward[lane]) - BASE_RADIUS) if lane.any() else c.lidar_range
        seen = [(body.body, keypoints(p["x"], p["y"], p["heading"], waving=bool(p["gesture"])), p["heading"])
                for body, p in zip(self.people, self._people) if p["present"]]
        position, camera_yaw = self.base.camera_pose()
        detections = self.detector.detect(seen, position, camera_yaw)
        return {
            "pose_x": float(x), "pose_y": float(y), "pose_yaw": float(yaw), "speed": float(self.base.velocity[0]),
            # Most keypoints are zeros (nobody in view); rounding only the others gives the same floats, faster.
            "keypoints": [round(v, 4) if v else v for v in detections.ravel().tolist()],
            "blocked_path": blocked_path(ranges, self.lidar.angles, BASE_RADIUS + c.blocked_margin,
                                         c.blocked_distance, BASE_RADIUS),
            "obstacle_ahead": min(ahead, c.lidar_range),
            "collision": bool(collision), "person_contact": bool(contact),
            "sound_started": sound, "speaking": self._speaking_left > 0.0,
            "joint_frames": frames,
        }
