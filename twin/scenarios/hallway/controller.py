"""Hallway: the policy picks a sound and a motion each step; the controller drives the wheels.

Motions: go (cruise along the corridor's centre), slow, stop, keep_right
(slowly to the right-hand side, to make room), follow (keep 1.2 m behind
whoever is ahead). Whatever the motion, the controller stops when the LiDAR
sees anything closer than the safety distance ahead, and stops at the goal.
Odometry comes from the wheel encoders over CAN. A decision is {"sound": 0-6, "motion": 0-4}; a learner's
action is the pair [sound, motion].
"""

from __future__ import annotations

import math

import gymnasium
import numpy as np

import robots
from twin.can.joints import WHEEL_SPEED
from twin.policy.controller import Controller, decision_index
from twin.policy.core import Observation
from twin.robots.mobile import CAN_JOINTS, TRACK, WHEEL_RADIUS, wheel_speeds
from twin.scenarios.hallway import observation
from twin.scenarios.hallway.config import MOTIONS
from twin.scenarios.user_behaviour import SOUNDS

LOOKAHEAD = 1.5  # m, pure pursuit
FOLLOW_GAP = 1.2  # m


class HallwayController(Controller):
    dbc = robots.path("mobile_base.dbc")
    joints = CAN_JOINTS
    messages = WHEEL_SPEED

    def __init__(self, config) -> None:
        super().__init__(config)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (observation.SIZE,), np.float64)
        self.decision_space = gymnasium.spaces.Dict({"sound": gymnasium.spaces.Discrete(len(SOUNDS)),
                                                     "motion": gymnasium.spaces.Discrete(len(MOTIONS))})
        self.action_space = gymnasium.spaces.MultiDiscrete([len(SOUNDS), len(MOTIONS)])
        self.reset(0)

    def reset(self, seed: int) -> None:
        self.pose = np.array([self.config.start_x, 0.0, 0.0])
        self._wheels: np.ndarray | None = None
        self.sound, self.motion = 0, MOTIONS.index("stop")

    def observe(self, tick, inputs, positions, velocities) -> Observation:
        if self._wheels is not None:  # dead reckoning on the encoder angles
            left, right = (positions - self._wheels) * WHEEL_RADIUS
            distance, turn = (left + right) / 2, (right - left) / TRACK
            yaw = self.pose[2] + turn / 2
            self.pose = self.pose + [distance * math.cos(yaw), distance * math.sin(yaw), turn]
        self._wheels = np.array(positions, dtype=float)
        v = WHEEL_RADIUS * (velocities[0] + velocities[1]) / 2
        w = WHEEL_RADIUS * (velocities[1] - velocities[0]) / TRACK
        odometry = [self.pose[0], self.pose[1], self.pose[2], v, w]
        return Observation(tick, observation.observe(inputs, odometry), positions, velocities)

    def decide(self, decision) -> None:
        self.sound, self.motion = int(decision["sound"]), int(decision["motion"])

    def command(self, tick, obs):
        c = self.config
        x, y, yaw = obs.vector[observation.ODOMETRY][:3]
        ahead = obs.vector[observation.AHEAD]
        motion = MOTIONS[self.motion]
        lane = -(c.width / 2 - 0.55) if motion == "keep_right" else 0.0
        speed = {"go": c.cruise_speed, "slow": c.slow_speed, "stop": 0.0, "keep_right": c.slow_speed,
                 "follow": min(c.cruise_speed, max(0.0, 0.8 * (ahead - FOLLOW_GAP)))}[motion]
        if ahead < c.safety_distance or x >= c.goal_x:
            speed = 0.0
        # Pure pursuit towards a point LOOKAHEAD ahead on the lane.
        alpha = math.atan2(lane - y, LOOKAHEAD) - yaw
        alpha = math.atan2(math.sin(alpha), math.cos(alpha))
        turn = 2 * max(speed, 0.2) * math.sin(alpha) / LOOKAHEAD
        return list(wheel_speeds(speed, turn)), {"sound": self.sound, "motion": self.motion}

    def idle_outputs(self):
        return {"sound": 0, "motion": MOTIONS.index("stop")}

    def from_action(self, action):
        sound, motion = (int(a) for a in np.asarray(action).ravel())
        return {"sound": sound, "motion": motion}

    def to_action(self, decision):
        return np.array([decision["sound"], decision["motion"]], dtype=np.int64)

    @property
    def safe_action(self):
        return np.array([SOUNDS.index("no_sound"), MOTIONS.index("stop")], dtype=np.int64)

    def external_description(self):
        return {"sounds": list(SOUNDS), "motions": list(MOTIONS)}

    def external_decision_schema(self):
        index = lambda names: {"type": "integer", "minimum": 0, "maximum": len(names) - 1,  # noqa: E731
                               "description": "an index into " + ", ".join(names)}
        return {"type": "object", "required": ["sound", "motion"],
                "properties": {"sound": index(SOUNDS), "motion": index(MOTIONS)}}

    def external_outputs(self, decision):
        return {"sound": int(decision["sound"]), "motion": int(decision["motion"])}

    def external_decision(self, outputs):
        sound, motion = decision_index(outputs, "sound", len(SOUNDS)), decision_index(outputs, "motion", len(MOTIONS))
        return {"sound": sound, "motion": motion}
