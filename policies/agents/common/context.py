"""What an agent observes, kept tick by tick: the state, the intent belief, the action mask (with the
counterexample automaton's), the KL weight, and what its View adds (the recent states, the episode's
sub-trajectories, its previous decision).

The same AgentContext feeds the agent in training (inside the env) and in
serving (inside the policy service), so a trained agent sees in a twin
exactly what it saw while it learned.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass

import gymnasium
import numpy as np

from policies.agents.common.automaton import CounterexampleAutomaton
from policies.agents.common.long_term import SEGMENT
from policies.agents.common.safety import DeviationSignal
from policies.agents.options import HISTORY_OF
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
    history_of: what the history's states are: "ticks", one a control step (the current one last), so 10
    span a second at the default 0.1 s step; or "decisions", the state at each of the agent's last decisions
    (not the current one), the study's window of interactions ("At each interaction, the system receives
    ... behavioral history"), so that a request heard seconds ago is still in view after the person falls
    silent.
    previous_action: the agent's previous decision as a one-hot (per dimension, concatenated; zeros before
    the first), which the features embed as ψ(a) = W_a · one_hot(a) (eq. 1); discrete actions only.
    long_term: the last `long_term` sub-trajectories of the episode (SEGMENT states each, oldest first, all
    zeros until seen), for the multi-timescale value (policies.agents.common.long_term); 0: none.
    """

    masking: bool = True
    intent_in_state: bool = True
    history: int = 0
    previous_action: bool = False
    long_term: int = 0
    history_of: str = "ticks"

    def __post_init__(self) -> None:
        if self.history_of not in HISTORY_OF:
            raise TwinError(f"the history is of {' or '.join(HISTORY_OF)}, got {self.history_of!r}")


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
    if view.long_term:
        spaces["trajectories"] = Box(-np.inf, np.inf, (view.long_term, SEGMENT, task.state_size), np.float32)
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
    signal of eqs. 7-9 (None: no KL penalty). view: see View. automaton: the counterexample automaton
    (section 3.4; None: none), whose illegal transitions the action mask adds."""

    def __init__(self, task: Task, belief: IntentBelief | None = None, deviation: DeviationSignal | None = None,
                 view: View = DEFAULT_VIEW, automaton: CounterexampleAutomaton | None = None) -> None:
        self.task, self.belief, self.deviation, self.view = task, belief, deviation, view
        self.automaton = automaton
        self.worst_deviation = np.zeros(3)  # Table 1's triggers since the last decision, each at its largest
        self.space = observation_space(task, belief, deviation is not None, view)
        self._vector: np.ndarray | None = None
        self._previous: np.ndarray | None = None
        self._history: collections.deque = collections.deque(maxlen=view.history)
        self._previous_action = np.zeros(task.mask_size, np.float32)
        self._segment: list[np.ndarray] = []  # the sub-trajectory being filled
        self._segments: collections.deque = collections.deque(maxlen=view.long_term)

    def reset(self, seed: int) -> None:
        if self.belief is not None:
            self.belief.reset(seed)
        if self.deviation is not None:
            self.deviation.reset()
        self._vector = self._previous = None
        self.worst_deviation = np.zeros(3)
        self._history.clear()
        self._previous_action[:] = 0.0
        self._segment = []
        self._segments.clear()

    def acted(self, action) -> None:
        """The decision the agent took (in its action space), for the next observation's previous_action;
        with a history of decisions, the state it was taken in joins the history."""
        if self.view.history and self.view.history_of == "decisions":
            self._history.append(self.state())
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
        if self.view.history and self.view.history_of == "ticks":
            self._history.append(self.state())
        if self.view.long_term:
            self._segment.append(self.state())
            if len(self._segment) == SEGMENT:
                self._segments.append(np.stack(self._segment))
                self._segment = []
        if self.belief is not None:
            self.belief.update(vector)
        if self.deviation is not None or self.automaton is not None:
            indicators = self.task.deviation(vector, self._previous)
            if indicators is not None:
                self.worst_deviation = np.maximum(self.worst_deviation, indicators)
            if indicators is not None and self.deviation is not None:
                consistency = self.belief.consistency() if self.belief is not None else 1.0
                self.deviation.update(indicators, consistency)

    @property
    def vector(self) -> np.ndarray | None:
        """The observation vector now."""
        return self._vector

    def state(self) -> np.ndarray:
        """The agent's state now."""
        state = self.task.state(self._vector)
        return state if self.view.intent_in_state else self.task.without_intent(state)

    def observation(self) -> dict[str, np.ndarray]:
        """The agent's observation now."""
        obs = {"state": self.state()}
        if self.view.history:
            window = np.zeros((self.view.history, self.task.state_size), np.float32)
            if self._history:
                window[-len(self._history):] = np.stack(self._history)
            obs["history"] = window
        if self.view.previous_action:
            obs["previous_action"] = self._previous_action.copy()
        if self.view.long_term:
            trajectories = np.zeros((self.view.long_term, SEGMENT, self.task.state_size), np.float32)
            if self._segments:
                trajectories[-len(self._segments):] = np.stack(self._segments)
            obs["trajectories"] = trajectories
        if self.belief is not None:
            obs["belief"] = self.belief.probabilities().astype(np.float32)
            obs["consistency"] = np.array([self.belief.consistency()], dtype=np.float32)
        if "action_mask" in self.space.spaces:
            mask = self.task.action_mask(self._vector) if self.view.masking else None
            mask = np.ones(self.task.mask_size, np.float32) if mask is None else mask
            if self.automaton is not None and self.view.masking:
                mask = mask * self.automaton.mask(obs["state"])
                if not mask.any():  # the automaton never leaves the robot without a safe choice
                    mask = self.task.action_mask(self._vector)
            obs["action_mask"] = mask
        if self.deviation is not None:
            obs["kl_weight"] = np.array([self.deviation.alpha], dtype=np.float32)
        return obs
