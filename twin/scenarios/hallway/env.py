"""twin/Hallway-v0: a mobile robot in a hospital hallway choosing sounds and motions.

Observation (Dict): keypoints (5 people x 25 BODY_25 parts x pixel_x, pixel_y,
point_z, score), blocked_path (1), obstacle_ahead (m), odometry (x, y, yaw,
speed, turn rate from the wheel encoders), speaking (1 while a sound plays).
Action (MultiDiscrete [7, 5]): [sound, motion], one each control step (0.1 s): sound 0-6 (no_sound,
happy, hello, oops, oh_surprised_block, request_assistance, thankyou-bye), motion 0-4 (go, slow, stop,
keep_right, follow).
Reward: +1 for each event the robot handles as the study's researcher would,
-1 for running into a person, -0.2 for bumping into anything else, +2 on
reaching the goal, -0.01 a step until then. Truncated after `steps` steps.
"""

from __future__ import annotations

import gymnasium
import numpy as np

from twin import config as configuration
from twin.scenarios.env import CoSimEnv
from twin.scenarios.hallway import observation
from twin.scenarios.hallway.config import HallwayConfig

Box = gymnasium.spaces.Box


class HallwayEnv(CoSimEnv):
    """pedestrians: 1-5, or 0 to draw the count as in the study. steps: episode length. config: a full
    HallwayConfig (overrides both). fmu: the UserBehaviour FMU."""

    scenario_name = "hallway"

    def __init__(self, pedestrians: int = 0, steps: int = 900, config=None, fmu=None) -> None:
        config = config or configuration.replace(HallwayConfig(), pedestrians=pedestrians, steps=steps)
        super().__init__(config, fmu)
        c = self.config
        self.observation_space = gymnasium.spaces.Dict({
            "keypoints": Box(0.0, np.float32(max(c.camera_width, c.camera_height, c.lidar_range)),
                             (observation.PEOPLE, observation.PARTS, observation.FIELDS), np.float32),
            "blocked_path": Box(0.0, 1.0, (1,), np.float32),
            "obstacle_ahead": Box(0.0, np.float32(c.lidar_range), (1,), np.float32),
            "odometry": Box(-np.inf, np.inf, (5,), np.float32),
            "speaking": Box(0.0, 1.0, (1,), np.float32),
        })

    def observation(self, obs):
        v = obs.vector.astype(np.float32)
        return {"keypoints": observation.keypoints(v).copy(), "blocked_path": v[[observation.BLOCKED]],
                "obstacle_ahead": v[[observation.AHEAD]], "odometry": v[observation.ODOMETRY].copy(),
                "speaking": v[[observation.SPEAKING]]}

    def info(self) -> dict:
        user, world = self.master.outputs["user"], self.master.outputs["world"]
        return {"tick": self.master.tick, "event": user["hallway.event"], "actor_state": user["hallway.person0.state"],
                "pose_x": world["pose_x"], "collision": bool(world["collision"])}
