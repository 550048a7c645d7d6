"""The environment an agent learns in: a scenario's co-simulation env seen through its Task and AgentContext."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium

from policies.agents.common.context import AgentContext
from policies.agents.common.safety import DeviationSignal
from policies.agents.common.store import AgentInfo, belief_file
from policies.agents.tasks.core import task_for
from policies.belief.model import IntentBelief


def scenario_env(scenario: str, config, fmu=None):
    """The scenario's co-simulation env (twin/Reaching-v0, twin/Hallway-v0, twin/HomeAssistant-v0)."""
    if scenario == "reaching":
        from twin.envs.reaching import ReachingEnv as Env
    elif scenario == "hallway":
        from twin.envs.hallway import HallwayEnv as Env
    else:
        from twin.envs.home import HomeEnv as Env
    return Env(config=config, fmu=fmu)


def make_context(scenario: str, config, belief: Path | IntentBelief | None, kl_weight: float | None,
                 masking: bool = True) -> AgentContext:
    """belief: a belief model or its file (None: no intent). kl_weight: λ_δ of eq. (9) (None: no KL penalty)."""
    task = task_for(scenario, config)
    model = IntentBelief.load(belief, config) if isinstance(belief, (str, Path)) else belief
    deviation = DeviationSignal(kl_weight) if kl_weight is not None else None
    return AgentContext(task, model, deviation, masking)


def agent_context(folder: Path, info: AgentInfo, config, belief: IntentBelief | None = None) -> AgentContext:
    """The context the trained agent in `folder` decides in; belief: its belief model if already loaded."""
    return make_context(info.scenario, config, belief or belief_file(folder, info), info.kl_weight, info.masking)


class AgentEnv(gymnasium.Env):
    """scenario, config: what to run. belief, kl_weight, masking: see make_context. fmu: the FMU to use.

    reset(seed) draws the run's seed from `seed`; an episode on run seed S is the run `twin run --seed S`.
    """

    metadata = {"render_modes": []}

    def __init__(self, scenario: str, config, belief: Path | None = None, kl_weight: float | None = None,
                 masking: bool = True, fmu=None) -> None:
        self.inner = scenario_env(scenario, config, fmu)
        self.context = make_context(scenario, config, belief, kl_weight, masking)
        self.task = self.context.task
        self.inner.tick_listeners.append(self.context.observe)
        self.observation_space = self.context.space
        self.action_space = self.task.action_space

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        run_seed = int((options or {}).get("run_seed", self.np_random.integers(0, 2**31 - 1)))
        self.context.reset(run_seed)
        _, info = self.inner.reset(options={"run_seed": run_seed})
        return self.context.observation(), info

    def step(self, action):
        _, reward, truncated = self.inner.run_decision(self.task.decision(action))
        return self.context.observation(), reward, False, truncated, self.inner.info(self.inner.master)

    def close(self) -> None:
        self.inner.close()
