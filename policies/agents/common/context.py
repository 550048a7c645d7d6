"""What an agent observes, kept tick by tick: the state, the intent belief, the action mask, the KL weight.

The same AgentContext feeds the agent in training (inside the env) and in
serving (inside the policy service), so a trained agent sees in a twin
exactly what it saw while it learned.
"""

from __future__ import annotations

import gymnasium
import numpy as np

from policies.agents.common.safety import DeviationSignal
from policies.belief.model import IntentBelief
from twin.policy.core import Observation
from twin.scenarios.task import Task

Box = gymnasium.spaces.Box


def observation_space(task: Task, belief: IntentBelief | None, deviation: bool) -> gymnasium.spaces.Dict:
    spaces = {"state": Box(-np.inf, np.inf, (task.state_size,), np.float32)}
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
    signal of eqs. 7-9 (None: no KL penalty)."""

    def __init__(self, task: Task, belief: IntentBelief | None = None, deviation: DeviationSignal | None = None,
                 masking: bool = True) -> None:
        self.task, self.belief, self.deviation, self.masking = task, belief, deviation, masking
        self.space = observation_space(task, belief, deviation is not None)
        self._vector: np.ndarray | None = None
        self._previous: np.ndarray | None = None

    def reset(self, seed: int) -> None:
        if self.belief is not None:
            self.belief.reset(seed)
        if self.deviation is not None:
            self.deviation.reset()
        self._vector = self._previous = None

    def observe(self, observation: Observation) -> None:
        """Every tick, decision or not."""
        vector = np.asarray(observation.vector, dtype=np.float64)
        self._previous, self._vector = self._vector, vector
        if self.belief is not None:
            self.belief.update(vector)
        if self.deviation is not None:
            indicators = self.task.deviation(vector, self._previous)
            if indicators is not None:
                consistency = self.belief.consistency() if self.belief is not None else 1.0
                self.deviation.update(indicators, consistency)

    def observation(self) -> dict[str, np.ndarray]:
        """The agent's observation now."""
        obs = {"state": self.task.state(self._vector)}
        if self.belief is not None:
            obs["belief"] = self.belief.probabilities().astype(np.float32)
            obs["consistency"] = np.array([self.belief.consistency()], dtype=np.float32)
        if "action_mask" in self.space.spaces:
            mask = self.task.action_mask(self._vector) if self.masking else None
            obs["action_mask"] = np.ones(self.task.mask_size, np.float32) if mask is None else mask
        if self.deviation is not None:
            obs["kl_weight"] = np.array([self.deviation.alpha], dtype=np.float32)
        return obs
