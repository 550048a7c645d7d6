"""Hallway: a sound and a motion each step from keypoints, LiDAR and odometry; the event's actor's intent."""

from __future__ import annotations

import numpy as np

from twin.participant import Values
from twin.scenarios.hallway import observation as o
from twin.scenarios.hallway.config import MOTIONS
from twin.scenarios.task import Intents, Task
from twin.scenarios.user_behaviour import HALLWAY_EVENTS, SOUNDS

NET = {"net_arch": [128, 128, 128]}  # the home-assistant study's three-layer policy network
PPO = {"n_steps": 512, "n_epochs": 4, "batch_size": 64, "learning_rate": 3e-4, "gamma": 0.99, "gae_lambda": 0.95,
       "clip_range": 0.2, "ent_coef": 0.01, "policy_kwargs": NET}  # study 000: 512-step rollouts, 4 epochs, 64


class HallwayTask(Task):
    scenario = "hallway"
    algorithms = ("ppo",)
    defaults = {"ppo": PPO}

    def __init__(self, config, action_space) -> None:
        super().__init__(config, action_space)
        self.state_size = o.PEOPLE * o.PARTS * o.FIELDS + 6
        self._blocked_motions = np.array([m in ("go", "follow") for m in MOTIONS])

    def state(self, vector):
        c = self.config
        v = np.nan_to_num(np.asarray(vector, dtype=np.float64))
        keypoints = o.keypoints(v).copy()
        keypoints[..., o.PIXEL] /= c.camera_width
        keypoints[..., o.DEPTH] /= c.lidar_range
        x, y, yaw, speed, turn = v[o.ODOMETRY]
        return np.concatenate([keypoints.ravel(), [v[o.BLOCKED], v[o.AHEAD] / c.lidar_range, x / c.length, y, speed,
                                                   v[o.SPEAKING]]]).astype(np.float32)

    def intents(self, target: str = "intent") -> Intents:
        return HallwayIntents(self.config.camera_width, self.config.lidar_range)

    def action_mask(self, vector):
        """Driving on into a blocked path is unsafe; every sound is allowed."""
        motions = np.ones(len(MOTIONS))
        if vector[o.BLOCKED] > 0.5:
            motions[self._blocked_motions] = 0.0
        return np.concatenate([np.ones(len(SOUNDS)), motions]).astype(np.float32)

    def deviation(self, vector, previous):
        """[Δspeech, Δface, Δact]: the hallway has no speech of the people; the nearest person's closing in
        (their keypoints' depth falling) stands for the face, a bump or a blocked path for an interruption."""
        if previous is None:
            return np.zeros(3)

        def depth(v):
            keypoints = o.keypoints(v)
            return float(np.min(np.where(keypoints[..., o.SCORE] > 0, keypoints[..., o.DEPTH], 8.0)))

        return np.array([0.0, max(0.0, depth(previous) - depth(vector)), float(vector[o.BLOCKED])])

    def safe(self, reward, info):
        return not info.get("collision", False)


class HallwayIntents(Intents):
    """What the event's actor is up to: none, block, guide, greet; evidence: keypoints, LiDAR, motion."""

    names = HALLWAY_EVENTS
    size = o.PEOPLE * o.PARTS * o.FIELDS + 5

    def __init__(self, camera_width: float = 640.0, lidar_range: float = 8.0) -> None:
        self._width, self._range = camera_width, lidar_range

    def truth(self, user: Values) -> int:
        return int(user["hallway.event"])

    def features(self, vector: np.ndarray) -> np.ndarray:
        v = np.nan_to_num(np.asarray(vector, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)
        keypoints = o.keypoints(v).copy()
        keypoints[..., o.PIXEL] /= self._width
        keypoints[..., o.DEPTH] /= self._range
        return np.concatenate([keypoints.ravel(), [v[o.BLOCKED], v[o.AHEAD] / self._range, v[o.SPEED],
                                                   v[o.TURN_RATE], v[o.SPEAKING]]])
