"""Reaching: four joint torques from the study's 33 observations; the Reacher study's hyperparameters; the
person's target preference as the intent."""

from __future__ import annotations

import numpy as np

from twin.participant import Values
from twin.scenarios.reaching import observation as o
from twin.scenarios.task import Intents, Task

NET = {"net_arch": [128, 128]}  # the Reacher agents: two hidden layers of 128 units
# Unit scale of each of the 33 observations (m, -, m/s, rad/s, m, m, -), in the study's order: segment
# positions, quaternions, velocities, angular velocities, hand, goal, presence. The study's agents
# normalise their inputs (ML-Agents' `normalize`); fixed scales do the same here and need no running
# statistics, so a served agent sees exactly what it learned on. A flailing arm spins at up to 100 rad/s.
SCALE = np.repeat([0.3, 1.0, 2.0, 20.0, 0.3, 0.36, 1.0], [6, 8, 6, 6, 3, 3, 1]).astype(np.float32)


class ReachingTask(Task):
    scenario = "reaching"
    algorithms = ("ppo", "sac")
    state_size = o.SIZE
    belief_conditions = tuple({"p_right": p} for p in (0.0, 0.25, 0.5, 0.75, 1.0))
    # The Reacher study, Table A1 (ML-Agents names mapped to Stable-Baselines3's); n_steps is the
    # buffer size 20240 shared by the environments.
    defaults = {
        "ppo": {"n_steps": 20240, "batch_size": 2024, "n_epochs": 3, "learning_rate": 3e-4, "ent_coef": 0.005,
                "clip_range": 0.2, "gae_lambda": 0.95, "gamma": 0.995, "policy_kwargs": NET},
        "sac": {"batch_size": 256, "buffer_size": 500_000, "learning_rate": 3e-4, "tau": 0.005,
                "ent_coef": "auto_1.0", "gamma": 0.995, "learning_starts": 1000, "policy_kwargs": NET,
                # One gradient step per env step collected, with any number of envs: ML-Agents' SAC
                # (steps_per_update 1), which the study ran with its defaults.
                "train_freq": 1, "gradient_steps": -1},
    }

    def state(self, vector):
        return np.asarray(vector, dtype=np.float32) / SCALE

    def safe(self, reward: float, info: dict) -> bool:
        # Every step moves the hand and so costs a little effort (the displacement term); no step of the
        # scripted reach is unsafe, so all of them are cloned.
        return True

    def intents(self, target: str = "intent") -> Intents:
        return ReachingIntents(self.config.p_right)


class ReachingIntents(Intents):
    """The person's target preference (left, balanced, right): where targets will appear.

    Truth: balanced in the curriculum's first half; in the second half right when p_right > 0.5, left
    when below. Evidence: the side of each new target, seen once, on the tick it appears.
    """

    names = ("left", "balanced", "right")
    size = 2

    def __init__(self, p_right: float = 0.5) -> None:
        self.p_right = p_right
        self.reset()

    def reset(self) -> None:
        self._present = False

    def truth(self, user: Values) -> int:
        if int(user["reaching.curriculum_phase"]) < 2 or abs(self.p_right - 0.5) < 1e-9:
            return 1
        return 2 if self.p_right > 0.5 else 0

    def features(self, vector: np.ndarray) -> np.ndarray:
        present = bool(np.isfinite(vector[o.PRESENT]) and vector[o.PRESENT] > 0.5)
        onset, self._present = present and not self._present, present
        goal_x = vector[o.GOAL.start]
        if not onset or not np.isfinite(goal_x):
            return None
        return np.array([1.0, 0.0]) if goal_x > 0 else np.array([0.0, 1.0])
