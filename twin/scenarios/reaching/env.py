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
from twin.scenarios.env import CoSimEnv
from twin.scenarios.reaching import observation
from twin.scenarios.reaching.config import ReachingConfig


class ReachingEnv(CoSimEnv):
    """p_right: P(target on the right) in the episode's second half. steps: episode length.
    config: a full ReachingConfig (overrides both). fmu: the UserBehaviour FMU."""

    scenario_name = "reaching"

    def __init__(self, p_right: float = 0.5, steps: int = 4000, config=None, fmu=None) -> None:
        super().__init__(config or configuration.replace(ReachingConfig(), p_right=p_right, steps=steps), fmu)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (observation.SIZE,), np.float32)

    def info(self) -> dict:
        user, world = self.master.outputs["user"], self.master.outputs["world"]
        info = {"tick": self.master.tick, "targets_presented": user["reaching.targets_presented"],
                "targets_touched": user["reaching.targets_touched"], "isi_end": user["reaching.isi_end"],
                "curriculum_phase": user["reaching.curriculum_phase"], "hand_x": world["hand_x"]}
        if user["reaching.isi_end"]:  # the study's centering measure, with the P(x = +9) in force
            p_x = self.config.p_right if user["reaching.curriculum_phase"] == 2 else 0.5
            info["measure"] = {"hand_x": world["hand_x"], "hand_y": world["hand_y"], "hand_z": world["hand_z"],
                               "p_x": p_x}
        return info
