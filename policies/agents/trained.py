"""A trained agent as a policy of the policy service: `twin run SCENARIO --policy DIR`.

It keeps the agent's context (belief, deviation signal) from tick to tick
exactly as the training env did, and decides deterministically (the mean
action, or the most probable one).
"""

from __future__ import annotations

from pathlib import Path

import torch

from policies.agents.common.env import agent_context
from policies.agents.common.inference import act
from policies.agents.common.store import AgentInfo, load_model
from policies.core import Observation, Policy
from twin.errors import TwinError


class TrainedPolicy(Policy):
    """folder: the agent's folder (twin train --out). scenario, config: the run it serves."""

    def __init__(self, folder: Path, scenario: str, config) -> None:
        self.folder = Path(folder)
        self.info = AgentInfo.load(self.folder)
        if self.info.scenario != scenario:
            raise TwinError(f"{folder} was trained for the {self.info.scenario} scenario, not {scenario}")
        torch.set_num_threads(1)  # the same arithmetic in every process: actions repeat bit for bit
        self.context = agent_context(self.folder, self.info, config)
        self.model = load_model(self.folder, self.info, space=self.context.space)

    def reset(self, seed: int) -> None:
        self.context.reset(seed)

    def observe(self, observation: Observation) -> None:
        self.context.observe(observation)

    def act(self, observation: Observation):
        return self.context.task.decision(act(self.model, [self.context.observation()])[0])
