"""The learner's view of a scenario: its AgentContext, and the wrapper that puts it on the scenario's
Gymnasium env."""

from __future__ import annotations

from pathlib import Path

import gymnasium
import numpy as np

from policies.agents.common.automaton import CounterexampleAutomaton, Sample
from policies.agents.common.context import DEFAULT_VIEW, AgentContext, View
from policies.agents.common.safety import DeviationSignal
from policies.belief.model import IntentBelief
from twin import scenarios


def make_context(scenario: str, config, belief: Path | IntentBelief | None, kl_weight: float | None,
                 view: View = DEFAULT_VIEW, automaton: CounterexampleAutomaton | None = None) -> AgentContext:
    """belief: a belief model or its file (None: no intent). kl_weight: λ_δ of eq. (9) (None: no KL penalty).
    view: see View. automaton: the counterexample automaton (None: none)."""
    model = IntentBelief.load(belief, config) if isinstance(belief, (str, Path)) else belief
    deviation = DeviationSignal(kl_weight) if kl_weight is not None else None
    return AgentContext(scenarios.get(scenario).make_task(config), model, deviation, view, automaton)


class AgentView(gymnasium.Wrapper):
    """A scenario env seen by a learner: the observation is its AgentContext's (state, intent belief,
    action mask, KL weight), kept tick by tick, also within one step of a long action.

    reset(seed) draws the run's seed from `seed`; an episode on run seed S is the run `twin run --seed S`.
    With a counterexample automaton, every decision becomes one of its samples (Table 1's triggers judged
    over the ticks of the step) and the reward gets its shaping term, -shaping · P(fail | q, a).
    """

    def __init__(self, env: gymnasium.Env, context: AgentContext) -> None:
        super().__init__(env)
        self.context, self.task = context, context.task
        env.unwrapped.reset_listeners.append(context.reset)
        env.unwrapped.tick_listeners.append(context.observe)
        self.observation_space = context.space

    def reset(self, *, seed: int | None = None, options=None):
        self._last_action, self._repeats = None, 0
        _, info = self.env.reset(seed=seed, options=options)
        return self.context.observation(), info

    def step(self, action):
        automaton = self.context.automaton
        before = self.context.state() if automaton is not None else None
        emotion = self.task.emotion(self.context.vector) if automaton is not None else None
        self.context.acted(action)
        self.context.worst_deviation[:] = 0.0
        _, reward, terminated, truncated, info = self.env.step(action)
        if automaton is not None:
            reward += self._counterexample(automaton, before, emotion, int(np.ravel(action)[0]), reward)
        return self.context.observation(), reward, terminated, truncated, info

    def _counterexample(self, automaton: CounterexampleAutomaton, before: np.ndarray, emotion: float | None,
                        action: int, reward: float) -> float:
        """Records the decision (taken in state `before`, the person's emotional positivity then `emotion`)
        as a sample of the automaton; returns the reward's shaping term."""
        gained = reward > 0
        if not self.task.lets_run_on(action):
            self._repeats = 0 if gained else (self._repeats + 1 if action == self._last_action else 1)
            self._last_action = action
        elif gained:
            self._repeats = 0
        worst = self.context.worst_deviation
        fluctuation = (max(worst[0], worst[1]) if emotion is None
                       else max(0.0, emotion - self.task.emotion(self.context.vector)))
        failed = automaton.is_failure(fluctuation, bool(worst[2] > 0), reward, self._repeats)
        automaton.record(Sample(before, action, self.context.state(), failed,
                                self.context.task.confidence(self.context.vector)))
        return automaton.shaping(before, action)


def agent_env(scenario: str, config, belief: Path | None = None, kl_weight: float | None = None,
              view: View = DEFAULT_VIEW, fmu=None, automaton: CounterexampleAutomaton | None = None) -> AgentView:
    """The scenario's env (run with `config`) as an agent with this belief, KL weight, view and automaton
    sees it (an automaton given to several envs learns from all of them)."""
    return AgentView(scenarios.get(scenario).env(config=config, fmu=fmu),
                     make_context(scenario, config, belief, kl_weight, view, automaton))
