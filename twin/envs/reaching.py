"""twin/Reaching-v0: the study's serial-reaction-time reaching task.

Observation: the study's 33 elements (arm kinematics, goal position, goal presence), float32.
Action: 4 values in [-1, 1], each scaled to its motor driver's torque limit.
Reward: the user-behaviour FMU's reward for the step: 1 - 0.001 k on a touch
k steps after onset, minus 0.0001 per study unit the hand moved.
Episodes are truncated after `steps` control steps (the study's 4000).
"""

from __future__ import annotations

import gymnasium
import numpy as np

from twin import config as configuration
from twin.envs.core import CoSimEnv
from twin.robots.arm import TORQUE_LIMITS
from twin.scenarios.reaching import observation
from twin.scenarios.reaching.scenario import ReachingScenario


class ReachingEnv(CoSimEnv):
    """p_right: P(target on the right) in the episode's second half. steps: episode length.
    config: a full ReachingConfig (overrides both). fmu: the UserBehaviour FMU."""

    scenario_class = ReachingScenario

    def __init__(self, p_right: float = 0.5, steps: int = 4000, config=None, fmu=None) -> None:
        config = config or configuration.replace(ReachingScenario.config_class(), p_right=p_right, steps=steps)
        super().__init__(config, fmu)
        self.limits = np.asarray(TORQUE_LIMITS, dtype=np.float64)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (observation.SIZE,), np.float32)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (len(TORQUE_LIMITS),), np.float32)

    def decision(self, action):
        return np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0) * self.limits

    def reward(self, master) -> float:
        return float(master.outputs["user"]["reaching.reward"])

    def info(self, master) -> dict:
        user = master.outputs["user"]
        return {"tick": master.tick, "targets_presented": user["reaching.targets_presented"],
                "targets_touched": user["reaching.targets_touched"], "isi_end": user["reaching.isi_end"],
                "curriculum_phase": user["reaching.curriculum_phase"], "hand_x": master.outputs["robot"]["hand_x"]}
