"""What a learner needs to know of a scenario: its state, what is unsafe, what deviates, what the intent
belief tracks, and the studies' hyperparameters. Each scenario's task.py fills these in; the learners
(policies.agents) read nothing of a scenario but its Task and its controller.

A Task maps the policy participant's observation vector (the same on every placement, in training and in
serving) to the agent's state. The agent acts in the controller's action_space.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar

import gymnasium
import numpy as np

from twin.participant import Values


class Intents(ABC):
    """What the intent belief tracks in a scenario: the hidden variable, its truth in the FMU, the evidence.

    names: the discrete intents (the belief's K states). size: length of the feature vector.
    """

    names: tuple[str, ...]
    size: int

    def reset(self) -> None:
        """Forget the previous ticks."""

    @abstractmethod
    def truth(self, user: Values) -> int:
        """The true intent in the FMU's outputs (for training labels and evaluation only)."""

    @abstractmethod
    def features(self, vector: np.ndarray) -> np.ndarray | None:
        """The likelihood network's input for one tick's observation vector, or None when the tick brings no
        evidence (the belief then only predicts). Missing modalities give zeros and their flags, and a
        non-finite value counts as missing, so nothing downstream sees a NaN."""


def modality(values: np.ndarray, missing: float) -> tuple[np.ndarray, float]:
    """A modality's values and flag, zeroed and flagged when missing or not finite."""
    values = np.asarray(values, dtype=np.float64)
    if missing > 0.5 or not np.all(np.isfinite(values)):
        return np.zeros_like(values), 1.0
    return values, 0.0


class Task(ABC):
    """config: the scenario's configuration. action_space: the controller's (what the agent acts in)."""

    scenario: ClassVar[str]
    state_size: int
    # Hyperparameters per algorithm (Stable-Baselines3 names), the studies' defaults.
    defaults: ClassVar[dict[str, dict[str, Any]]]
    algorithms: ClassVar[tuple[str, ...]]
    # What the intent belief can track ("intent", and e.g. "category" at home).
    targets: ClassVar[tuple[str, ...]] = ("intent",)
    # Run flags the belief's logged episodes cycle through, so that every intent is seen.
    belief_conditions: ClassVar[tuple[dict[str, Any], ...]] = ({},)

    def __init__(self, config, action_space: gymnasium.Space) -> None:
        self.config, self.action_space = config, action_space

    @abstractmethod
    def state(self, vector: np.ndarray) -> np.ndarray:
        """The agent's state (float32, roughly unit scale) for an observation vector."""

    @abstractmethod
    def intents(self, target: str = "intent") -> Intents:
        """What the intent belief tracks (target: one of `targets`)."""

    def without_intent(self, state: np.ndarray) -> np.ndarray:
        """The state with whatever in it encodes the intent removed: what an agent without intent (--no-intent)
        sees. Default: nothing in the state encodes it."""
        return state

    def confidence(self, vector: np.ndarray) -> float:
        """How much of the person the observation holds, 0-1 (the share of their modalities present): the
        counterexample automaton drops samples below 0.5 (Table 1). Default: all of it."""
        return 1.0

    def action_mask(self, vector: np.ndarray) -> np.ndarray | None:
        """1 for allowed, 0 for unsafe actions (per dimension, concatenated); None: nothing is masked."""
        return None

    def deviation(self, vector: np.ndarray, previous: np.ndarray | None) -> np.ndarray | None:
        """The raw behavioural deviation indicators [Δspeech, Δface, Δact] of eq. (7); None: none."""
        return None

    def emotion(self, vector: np.ndarray) -> float | None:
        """The person's smoothed emotional positivity in the observation, whose fall over a decision is
        Table 1's "user emotional fluctuation" for the counterexample automaton; None: the scenario has none
        (the automaton then judges the largest tick-to-tick fall of Δspeech and Δface)."""
        return None

    def lets_run_on(self, action: int) -> bool:
        """Whether the decision lets the running action run on (interruptible runs' `continue`): it starts
        nothing, so the automaton's behavioural stagnation does not count it as a repeat."""
        return False

    def safe(self, reward: float, info: dict) -> bool:
        """Whether a step of a demonstration counts as safe behaviour (no negative feedback)."""
        return reward >= 0.0

    @property
    def mask_size(self) -> int:
        space = self.action_space
        if isinstance(space, gymnasium.spaces.Discrete):
            return int(space.n)
        if isinstance(space, gymnasium.spaces.MultiDiscrete):
            return int(np.sum(space.nvec))
        return 0
