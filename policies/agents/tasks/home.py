"""Home assistant: one of 21 actions when the robot is free, from the person's signals and the robot's state."""

from __future__ import annotations

import gymnasium
import numpy as np

from policies.agents.tasks.core import Task
from twin.scenarios.home import observation as o
from twin.scenarios.home.actions import ACTIONS, K
from twin.scenarios.home.reward import face_positivity
from twin.scenarios.home.world import HomeMap

NET = {"net_arch": [128, 128, 128]}  # "a three layer fully connected policy network"
PPO = {"n_steps": 512, "n_epochs": 4, "batch_size": 64, "learning_rate": 3e-4, "gamma": 0.99, "gae_lambda": 0.95,
       "clip_range": 0.2, "ent_coef": 0.01, "policy_kwargs": NET}  # study 000, section 3.5


class HomeTask(Task):
    scenario = "home"
    algorithms = ("ppo",)
    state_size = o.SIZE
    defaults = {"ppo": PPO}

    def __init__(self, config) -> None:
        super().__init__(config)
        self.action_space = gymnasium.spaces.Discrete(len(ACTIONS))
        home = HomeMap()
        self._object_room = [home.room_of(*home.approach[i][:2]) for i in range(len(home.approach))]

    @property
    def safe_action(self):
        return ACTIONS.index((K["wait"], -1))

    def state(self, vector):
        return np.nan_to_num(np.asarray(vector, dtype=np.float32))

    def decision(self, action):
        return int(np.asarray(action).item())

    def action_of(self, decision):
        return int(decision)

    def action_mask(self, vector):
        """Picking with full hands or outside the object's room, placing with empty hands: unsafe."""
        room = int(np.argmax(vector[o.ROOM]))
        holding = int(np.argmax(vector[o.HOLDING])) - 1
        mask = np.ones(len(ACTIONS), dtype=np.float32)
        for i, (kind, arg) in enumerate(ACTIONS):
            if kind == K["pick"] and (holding >= 0 or self._object_room[arg] != room):
                mask[i] = 0.0
            elif kind == K["place"] and holding < 0:
                mask[i] = 0.0
        return mask

    def deviation(self, vector, previous):
        """[Δspeech, Δface, Δact] of eq. (7): the fall of the speech-emotion confidence and of the face's
        positivity since the last tick, and an interruption (idle feedback or a load increase)."""
        if previous is None:
            return np.zeros(3)

        def speech(v):
            return None if v[0] > 0.5 else float(v[4])

        def face(v):
            return None if v[5] > 0.5 else face_positivity(5.0 * np.asarray(v[6:13]))

        fall = lambda a, b: 0.0 if a is None or b is None else max(0.0, a - b)  # noqa: E731
        feedback = vector[o.FEEDBACK]
        interrupted = float(feedback[0] > 0.5 and (feedback[3] > 0.5 or feedback[2] > 0.0))
        return np.array([fall(speech(previous), speech(vector)), fall(face(previous), face(vector)), interrupted])
