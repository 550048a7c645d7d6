"""The hallway robot as ROS 2 sees it through `twin ros2 bridge hallway` (docs/ros2.md).

Published every step, stamped with the simulated time (relative names go under the bridge's namespace):

    joint_states          sensor_msgs/msg/JointState        wheel_left, wheel_right: encoder angle (rad) and
                                                            speed (rad/s) as they came over CAN; no effort
    odom                  nav_msgs/msg/Odometry             the controller's dead reckoning on those encoders,
                                                            frame odom (the corridor's: x along it, from the
                                                            start pose), child base_link; twist in base_link
    /clock                rosgraph_msgs/msg/Clock           the simulated time, for nodes with use_sim_time
    twin/keypoints        std_msgs/msg/Float32MultiArray    the head camera's BODY_25 keypoints, dims person (5)
                                                            x part (25) x field (4: pixel_x, pixel_y, depth m,
                                                            score); nearest person first, zeros if none
    twin/blocked_path     std_msgs/msg/Bool                 the LiDAR sees something in the lane ahead
    twin/obstacle_ahead   std_msgs/msg/Float32              distance to it, m
    twin/speaking         std_msgs/msg/Bool                 the speaker is playing a sound

Taken, and sampled once per step (the latest wins):

    cmd_vel      geometry_msgs/msg/Twist   a motion, by the table in motion_of()
    twin/motion  std_msgs/msg/String       a motion by name: go, slow, stop, keep_right, follow
    twin/sound   std_msgs/msg/String       a sound by name, played once: the next step's decision carries it,
                                           later ones no_sound until another comes (while the speaker is busy
                                           the twin drops it, as for any policy)

Until a motion comes the robot stops; a motion holds until another replaces it (the twin may run faster than
real time, so a timeout in wall-clock seconds would mean nothing to it). Whatever the motion, the controller
still stops for an obstacle closer than its safety distance and at the goal.
"""

from __future__ import annotations

import math
from typing import Any

from twin.errors import TwinError
from twin.robots.mobile import JOINTS
from twin.ros2 import messages as ros
from twin.ros2.bridge import Mapping
from twin.ros2.messages import Message, stamp
from twin.scenarios.hallway import observation
from twin.scenarios.hallway.config import MOTIONS, HallwayConfig
from twin.scenarios.user_behaviour import SOUNDS

STOP_BELOW = 0.05  # m/s of linear.x: slower is stop (the hallway has no turning on the spot)
RIGHT_BELOW = -0.05  # m/s of linear.y (REP 103: y is left), or
TURN_RIGHT_BELOW = -0.2  # rad/s of angular.z: keep right
# Between the default 'slow' and 'go' speeds (0.25 and 0.6 m/s): faster asks for go.
GO_FROM = (HallwayConfig().slow_speed + HallwayConfig().cruise_speed) / 2


def motion_of(twist: Message) -> str:
    """A Twist's hallway motion:

        linear.x <= 0.05 m/s                                           stop
        linear.x > 0.05 and (linear.y <= -0.05 or angular.z <= -0.2)   keep_right
        0.05 < linear.x < 0.425 m/s                                    slow
        linear.x >= 0.425 m/s                                          go

    (follow has no Twist: send it on twin/motion.)
    """
    values = [twist["linear"][a] for a in "xyz"] + [twist["angular"][a] for a in "xyz"]
    if not all(math.isfinite(v) for v in values):
        raise ValueError("a Twist with a non-finite component")
    forward, left, turn = twist["linear"]["x"], twist["linear"]["y"], twist["angular"]["z"]
    if forward <= STOP_BELOW:
        return "stop"
    if left <= RIGHT_BELOW or turn <= TURN_RIGHT_BELOW:
        return "keep_right"
    return "go" if forward >= GO_FROM else "slow"


class HallwayRos2(Mapping):
    scenario = "hallway"
    publications = {"joint_states": ros.JOINT_STATE, "odom": ros.ODOMETRY, "/clock": ros.CLOCK,
                    "twin/keypoints": ros.FLOAT32_MULTI_ARRAY, "twin/blocked_path": ros.BOOL,
                    "twin/obstacle_ahead": ros.FLOAT32, "twin/speaking": ros.BOOL}
    subscriptions = {"cmd_vel": ros.TWIST, "twin/motion": ros.STRING, "twin/sound": ros.STRING}

    def __init__(self) -> None:
        # The twin's names, until its init says them (commands may come before the episode starts).
        self.sounds, self.motions = list(SOUNDS), list(MOTIONS)
        self.motion = "stop"
        self.pending_sound: str | None = None
        self.motions_received: dict[str, int] = {}
        self.sounds_sent: dict[str, int] = {}
        self.sounds_superseded = 0

    def start(self, description: dict[str, Any]) -> None:
        super().start(description)
        # The names come from the init, as any external policy takes them (docs/protocol.md).
        self.sounds, self.motions = list(description.get("sounds", [])), list(description.get("motions", []))
        missing = [n for n in MOTIONS if n not in self.motions] + [n for n in ("no_sound",) if n not in self.sounds]
        if missing:
            raise TwinError(f"the twin's hallway decisions lack {', '.join(missing)}: a bridge of another version")

    def state(self, tick: int, time_ns: int, inputs) -> dict[str, Message]:
        vector = inputs["observation"]
        if len(vector) != observation.SIZE:
            raise ValueError(f"an observation of {len(vector)} numbers, the hallway's has {observation.SIZE}")
        header = {"stamp": stamp(time_ns), "frame_id": ""}
        x, y, yaw, speed, turn_rate = vector[observation.ODOMETRY]
        people, parts, fields = observation.PEOPLE, observation.PARTS, observation.FIELDS
        return {
            "joint_states": {"header": header, "name": list(JOINTS), "position": list(inputs["joint_position"]),
                             "velocity": list(inputs["joint_velocity"]), "effort": []},
            "odom": {"header": {**header, "frame_id": "odom"}, "child_frame_id": "base_link",
                     "pose": {"pose": {"position": {"x": x, "y": y, "z": 0.0},
                                       "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2),
                                                       "w": math.cos(yaw / 2)}}},
                     "twist": {"twist": {"linear": {"x": speed}, "angular": {"z": turn_rate}}}},
            "/clock": {"clock": header["stamp"]},
            "twin/keypoints": {"layout": {"dim": [
                {"label": "person", "size": people, "stride": people * parts * fields},
                {"label": "part", "size": parts, "stride": parts * fields},
                {"label": "field", "size": fields, "stride": fields}]},
                "data": vector[observation.KEYPOINTS]},
            "twin/blocked_path": {"data": vector[observation.BLOCKED] > 0.5},
            "twin/obstacle_ahead": {"data": vector[observation.AHEAD]},
            "twin/speaking": {"data": vector[observation.SPEAKING] > 0.5},
        }

    def receive(self, topic: str, message: Message) -> None:
        if topic == "twin/sound":
            name = message["data"]
            if name not in self.sounds:
                raise ValueError(f"no sound {name!r}; the sounds: {', '.join(self.sounds)}")
            self.sounds_superseded += self.pending_sound is not None
            self.pending_sound = name
            return
        motion = motion_of(message) if topic == "cmd_vel" else message["data"]
        if motion not in self.motions:
            raise ValueError(f"no motion {motion!r}; the motions: {', '.join(self.motions)}")
        self.motion = motion
        self.motions_received[motion] = self.motions_received.get(motion, 0) + 1

    def decision(self):
        sound, self.pending_sound = self.pending_sound or "no_sound", None
        if sound != "no_sound":
            self.sounds_sent[sound] = self.sounds_sent.get(sound, 0) + 1
        return {"sound": self.sounds.index(sound), "motion": self.motions.index(self.motion)}

    def report(self) -> dict[str, Any]:
        return {"motions_received": dict(self.motions_received), "sounds_sent": dict(self.sounds_sent),
                "sounds_superseded": self.sounds_superseded, "last_motion": self.motion}

    def summary_lines(self) -> list[str]:
        counted = lambda counts: ", ".join(f"{n} {c}" for n, c in counts.items()) or "none"  # noqa: E731
        return [f"motions taken: {counted(self.motions_received)} (the last: {self.motion}); sounds sent: "
                f"{counted(self.sounds_sent)}, {self.sounds_superseded} superseded by a later one"]
