"""twin/HomeAssistant-v0: a service robot at home with a person whose intents change, under sparse feedback.

Observation: the 52 numbers of twin.scenarios.home.observation (the person's
speech, face and semantic signals with their missing flags, the sparse
feedback, the robot's emotion reading, room, held object, nearness to the
person, current action), float32; never the person's true intent.
Action: Discrete(21), one of twin.scenarios.home.actions.ACTIONS (wait,
answer a topic, acknowledge, clarify, chat, nod, wave, point, navigate to a
room, pick an object, place). A step lasts until the action is done, so
one step is many control steps.
Reward: the study's eq. (2), summed over the control steps of the action.
"""

from __future__ import annotations

import gymnasium
import numpy as np

from twin import config as configuration
from twin.scenarios.env import CoSimEnv
from twin.scenarios.home import observation
from twin.scenarios.home.config import HomeConfig
from twin.scenarios.user_behaviour import TASKS


class HomeEnv(CoSimEnv):
    """sparsity: light, moderate or heavy. steps: episode length in control steps. config: a full HomeConfig
    (overrides both). fmu: the UserBehaviour FMU."""

    scenario_name = "home"

    def __init__(self, sparsity: str = "moderate", steps: int = 3000, config=None, fmu=None) -> None:
        super().__init__(config or configuration.replace(HomeConfig(), sparsity=sparsity, steps=steps), fmu)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (observation.SIZE,), np.float32)

    def info(self) -> dict:
        user = self.master.outputs["user"]
        return {"tick": self.master.tick, "intent": user["home.intent"], "category": user["home.category"],
                **{f"completed_{t}": user[f"home.tasks_completed_{t}"] for t in TASKS},
                **{f"requested_{t}": user[f"home.tasks_requested_{t}"] for t in TASKS}}
