"""What an agent observes, kept tick by tick: the state, the intent belief, the action mask, the KL weight,
the recent states.

The same AgentContext feeds the agent in training (inside the env) and in
serving (inside the policy service), so a trained agent sees in a twin
exactly what it saw while it learned.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass

import gymnasium
import numpy as np

from policies.agents.common.safety import DeviationSignal
from policies.belief.model import IntentBelief
from twin.errors import TwinError
from twin.policy.core import Observation
from twin.scenarios.task import Task

Box = gymnasium.spaces.Box


@dataclass(frozen=True)
class View:
    """How an agent sees a scenario besides its belief and KL weight.

    masking: unsafe actions are masked. intent_in_state: False for an agent without intent, whose state then
    has what encodes the intent removed (Task.without_intent; agents saved before that was so, True).
    history: the interaction history of section 3.1, the last `history` states (oldest first, zeros before
    the episode's first), for a GRU encoder (policies.agents.common.features); 0: none. The study: 10.
    previous_action: the agent's previous decision as a one-hot (per dimension, concatenated; zeros before
    the first), which the features embed as ψ(a) = W_a · one_hot(a) (eq. 1); discrete actions only.
    """

    masking: bool = True
    intent_in_state: bool = True
    history: int = 0
    previous_action: bool = False


DEFAULT_VIEW = View()


def observation_space(task: Task, belief: IntentBelief | None, deviation: bool,
                      view: View = DEFAULT_VIEW) -> gymnasium.spaces.Dict:
    spaces = {"state": Box(-np.inf, np.inf, (task.state_size,), np.float32)}
    if view.history:
        spaces["history"] = Box(-np.inf, np.inf, (view.history, task.state_size), np.float32)
    if view.previous_action:
        if not task.mask_size:
            raise TwinError("the action embedding (eq. 1) is for discrete actions; this scenario's are continuous")
        spaces["previous_action"] = Box(0.0, 1.0, (task.mask_size,), np.float32)
    if belief is not None:
        spaces["belief"] = Box(0.0, 1.0, (len(belief.names),), np.float32)
        spaces["consistency"] = Box(0.0, 1.0, (1,), np.float32)
    if task.mask_size:
        spaces["action_mask"] = Box(0.0, 1.0, (task.mask_size,), np.float32)
    if deviation:
        spaces["kl_weight"] = Box(0.0, np.inf, (1,), np.float32)
    return gymnasium.spaces.Dict(spaces)


class AgentContext:
    """task: the scenario's Task. belief: the intent belief (None: --no-intent). deviation: the KL weight
    signal of eqs. 7-9 (None: no KL penalty). view: see View."""

    def __init__(self, task: Task, belief: IntentBelief | None = None, deviation: DeviationSignal | None = None,
                 view: View = DEFAULT_VIEW) -> None:
        self.task, self.belief, self.deviation, self.view = task, belief, deviation, view
        self.space = observation_space(task, belief, deviation is not None, view)
        self._vector: np.ndarray | None = None
        self._previous: np.ndarray | None = None
        self._history: collections.deque = collections.deque(maxlen=view.history)
        self._previous_action = np.zeros(task.mask_size, np.float32)

    def reset(self, seed: int) -> None:
        if self.belief is not None:
            self.belief.reset(seed)
        if self.deviation is not None:
            self.deviation.reset()
        self._vector = self._previous = None
        self._history.clear()
        self._previous_action[:] = 0.0

    def acted(self, action) -> None:
        """The decision the agent took (in its action space), for the next observation's previous_action."""
        if not self.view.previous_action:
            return
        space, self._previous_action[:] = self.task.action_space, 0.0
        offsets = np.cumsum([0, *space.nvec[:-1]]) if isinstance(space, gymnasium.spaces.MultiDiscrete) else [0]
        for offset, choice in zip(offsets, np.ravel(action)):
            self._previous_action[int(offset) + int(choice)] = 1.0

    def observe(self, observation: Observation) -> None:
        """Every tick, decision or not."""
        vector = np.asarray(observation.vector, dtype=np.float64)
        self._previous, self._vector = self._vector, vector
        if self.view.history:
            self._history.append(self._state())
        if self.belief is not None:
            self.belief.update(vector)
        if self.deviation is not None:
            indicators = self.task.deviation(vector, self._previous)
            if indicators is not None:
                consistency = self.belief.consistency() if self.belief is not None else 1.0
                self.deviation.update(indicators, consistency)

    def _state(self) -> np.ndarray:
        state = self.task.state(self._vector)
        return state if self.view.intent_in_state else self.task.without_intent(state)

    def observation(self) -> dict[str, np.ndarray]:
        """The agent's observation now."""
        obs = {"state": self._state()}
        if self.view.history:
            window = np.zeros((self.view.history, self.task.state_size), np.float32)
            if self._history:
                window[-len(self._history):] = np.stack(self._history)
            obs["history"] = window
        if self.view.previous_action:
            obs["previous_action"] = self._previous_action.copy()
        if self.belief is not None:
            obs["belief"] = self.belief.probabilities().astype(np.float32)
            obs["consistency"] = np.array([self.belief.consistency()], dtype=np.float32)
        if "action_mask" in self.space.spaces:
            mask = self.task.action_mask(self._vector) if self.view.masking else None
            obs["action_mask"] = np.ones(self.task.mask_size, np.float32) if mask is None else mask
        if self.deviation is not None:
            obs["kl_weight"] = np.array([self.deviation.alpha], dtype=np.float32)
        return obs
