"""The learner's view of a scenario: its AgentContext, and the wrapper that puts it on the scenario's
Gymnasium env."""

from __future__ import annotations

from pathlib import Path

import gymnasium

from policies.agents.common.context import DEFAULT_VIEW, AgentContext, View
from policies.agents.common.safety import DeviationSignal
from policies.belief.model import IntentBelief
from twin import scenarios


def make_context(scenario: str, config, belief: Path | IntentBelief | None, kl_weight: float | None,
                 view: View = DEFAULT_VIEW) -> AgentContext:
    """belief: a belief model or its file (None: no intent). kl_weight: λ_δ of eq. (9) (None: no KL penalty).
    view: see View."""
    model = IntentBelief.load(belief, config) if isinstance(belief, (str, Path)) else belief
    deviation = DeviationSignal(kl_weight) if kl_weight is not None else None
    return AgentContext(scenarios.get(scenario).make_task(config), model, deviation, view)


class AgentView(gymnasium.Wrapper):
    """A scenario env seen by a learner: the observation is its AgentContext's (state, intent belief,
    action mask, KL weight), kept tick by tick, also within one step of a long action.

    reset(seed) draws the run's seed from `seed`; an episode on run seed S is the run `twin run --seed S`.
    """

    def __init__(self, env: gymnasium.Env, context: AgentContext) -> None:
        super().__init__(env)
        self.context, self.task = context, context.task
        env.unwrapped.reset_listeners.append(context.reset)
        env.unwrapped.tick_listeners.append(context.observe)
        self.observation_space = context.space

    def reset(self, *, seed: int | None = None, options=None):
        _, info = self.env.reset(seed=seed, options=options)
        return self.context.observation(), info

    def step(self, action):
        self.context.acted(action)
        _, reward, terminated, truncated, info = self.env.step(action)
        return self.context.observation(), reward, terminated, truncated, info


def agent_env(scenario: str, config, belief: Path | None = None, kl_weight: float | None = None,
              view: View = DEFAULT_VIEW, fmu=None) -> AgentView:
    """The scenario's env (run with `config`) as an agent with this belief, KL weight and view sees it."""
    return AgentView(scenarios.get(scenario).env(config=config, fmu=fmu),
                     make_context(scenario, config, belief, kl_weight, view))
