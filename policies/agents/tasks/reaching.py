"""Reaching: four joint torques from the study's 33 observations; the Reacher study's hyperparameters."""

from __future__ import annotations

import gymnasium
import numpy as np

from policies.agents.tasks.core import Task
from twin.robots.arm import TORQUE_LIMITS

LIMITS = np.asarray(TORQUE_LIMITS, dtype=np.float64)
NET = {"net_arch": [128, 128]}  # the Reacher agents: two hidden layers of 128 units
# Unit scale of each of the 33 observations (m, -, m/s, rad/s, m, m, -), in the study's order: segment
# positions, quaternions, velocities, angular velocities, hand, goal, presence. The study's agents
# normalise their inputs (ML-Agents' `normalize`); fixed scales do the same here and need no running
# statistics, so a served agent sees exactly what it learned on. A flailing arm spins at up to 100 rad/s.
SCALE = np.repeat([0.3, 1.0, 2.0, 20.0, 0.3, 0.36, 1.0], [6, 8, 6, 6, 3, 3, 1]).astype(np.float32)


class ReachingTask(Task):
    scenario = "reaching"
    algorithms = ("ppo", "sac")
    state_size = 33
    # The Reacher study, Table A1 (ML-Agents names mapped to Stable-Baselines3's); n_steps is the
    # buffer size 20240 shared by the environments.
    defaults = {
        "ppo": {"n_steps": 20240, "batch_size": 2024, "n_epochs": 3, "learning_rate": 3e-4, "ent_coef": 0.005,
                "clip_range": 0.2, "gae_lambda": 0.95, "gamma": 0.995, "policy_kwargs": NET},
        "sac": {"batch_size": 256, "buffer_size": 500_000, "learning_rate": 3e-4, "tau": 0.005,
                "ent_coef": "auto_1.0", "gamma": 0.995, "learning_starts": 1000, "policy_kwargs": NET},
    }

    def __init__(self, config) -> None:
        super().__init__(config)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (len(LIMITS),), np.float32)

    @property
    def safe_action(self):
        return np.zeros(len(LIMITS), dtype=np.float32)

    def state(self, vector):
        return np.asarray(vector, dtype=np.float32) / SCALE

    def safe(self, reward: float, info: dict) -> bool:
        # Every step moves the hand and so costs a little effort (the displacement term); no step of the
        # scripted reach is unsafe, so all of them are cloned.
        return True

    def decision(self, action):
        return np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0) * LIMITS

    def action_of(self, decision):
        return (np.asarray(decision, dtype=np.float64) / LIMITS).clip(-1.0, 1.0).astype(np.float32)
