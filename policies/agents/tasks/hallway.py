"""Hallway: a sound and a motion each step from keypoints, LiDAR and odometry."""

from __future__ import annotations

import gymnasium
import numpy as np

from policies.agents.tasks.core import Task
from twin.scenarios.hallway import observation as o
from twin.scenarios.hallway.config import MOTIONS, SOUNDS

NET = {"net_arch": [128, 128, 128]}  # the home-assistant study's three-layer policy network
PPO = {"n_steps": 512, "n_epochs": 4, "batch_size": 64, "learning_rate": 3e-4, "gamma": 0.99, "gae_lambda": 0.95,
       "clip_range": 0.2, "ent_coef": 0.01, "policy_kwargs": NET}  # study 000: 512-step rollouts, 4 epochs, 64


class HallwayTask(Task):
    scenario = "hallway"
    algorithms = ("ppo",)
    defaults = {"ppo": PPO}

    def __init__(self, config) -> None:
        super().__init__(config)
        self.action_space = gymnasium.spaces.MultiDiscrete([len(SOUNDS), len(MOTIONS)])
        self.state_size = o.PEOPLE * o.PARTS * o.FIELDS + 6
        self._blocked_motions = np.array([m in ("go", "follow") for m in MOTIONS])

    @property
    def safe_action(self):
        return np.array([SOUNDS.index("no_sound"), MOTIONS.index("stop")], dtype=np.int64)

    def state(self, vector):
        c = self.config
        v = np.nan_to_num(np.asarray(vector, dtype=np.float64))
        keypoints = o.keypoints(v).copy()
        keypoints[..., 0:2] /= c.camera_width
        keypoints[..., 2] /= c.lidar_range
        x, y, yaw, speed, turn = v[o.ODOMETRY]
        return np.concatenate([keypoints.ravel(), [v[o.BLOCKED], v[o.AHEAD] / c.lidar_range, x / c.length, y, speed,
                                                   v[o.SPEAKING]]]).astype(np.float32)

    def decision(self, action):
        sound, motion = (int(a) for a in np.asarray(action).ravel())
        return {"sound": sound, "motion": motion}

    def action_of(self, decision):
        return np.array([decision["sound"], decision["motion"]], dtype=np.int64)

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
        depth = lambda v: float(np.min(np.where(o.keypoints(v)[..., 3] > 0, o.keypoints(v)[..., 2], 8.0)))  # noqa: E731
        return np.array([0.0, max(0.0, depth(previous) - depth(vector)), float(vector[o.BLOCKED])])

    def safe(self, reward, info):
        return not info.get("collision", False)
