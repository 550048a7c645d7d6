"""A trained agent as a policy: `twin run SCENARIO --policy DIR`.

It keeps the agent's context (belief, deviation signal) from tick to tick
exactly as the training env did, and decides deterministically (the mean
action, or the most probable one).
"""

from __future__ import annotations

from pathlib import Path
from statistics import fmean, pstdev

from policies.agents.common.inference import act
from policies.agents.info import AgentInfo, check_scenario, is_agent
from policies.agents.store import agent_context, load_model
from policies.irl import reward as irl_reward
from twin.errors import TwinError
from twin.policy.controller import Controller
from twin.policy.core import Observation, Policy
from twin.policy.factory import PolicyRequest


class TrainedPolicy(Policy):
    """folder: the agent's folder (twin train --out). scenario, config: the run it serves. controller: the
    run's (it turns the agent's actions into decisions)."""

    def __init__(self, folder: Path, scenario: str, config, controller: Controller) -> None:
        self.folder = Path(folder)
        self.info = AgentInfo.load(self.folder)
        check_scenario(folder, self.info, scenario)
        self.controller = controller
        self.context = agent_context(self.folder, self.info, config)
        self.model = load_model(self.folder, self.info, space=self.context.space)

    @classmethod
    def make(cls, argument: str, request: PolicyRequest) -> Policy:
        """The `twin.policies` factory of `--policy DIR`."""
        if not is_agent(argument) and irl_reward.is_reward(argument):  # a twin irl reward: its argmax sound
            from policies.agents.dqn.sound import GreedyRewardPolicy

            irl_reward.check_scenario(argument, request.scenario)
            return GreedyRewardPolicy(Path(argument), request.config)
        if not is_agent(argument):
            raise TwinError(f"unknown policy '{argument}': not scripted, random, external, service:NAME, the "
                            f"folder of a trained agent (twin train --out) or of a reward (twin irl --out)")
        info = AgentInfo.load(Path(argument))
        check_scenario(argument, info, request.scenario)
        if info.algo == "bc":  # the cloned sound forest (a hallway plan's closed-loop baseline)
            from policies.agents.bc.sound import BcSoundPolicy

            return BcSoundPolicy(Path(argument), request.config)
        if info.algo == "dqn":  # the sound DQN on an IRL reward (twin dqn)
            from policies.agents.dqn.sound import DqnSoundPolicy

            return DqnSoundPolicy(Path(argument), request.config)
        return cls(Path(argument), request.scenario, request.config, request.controller)

    def reset(self, seed: int) -> None:
        self.context.reset(seed)
        self.scores: list[float] = []

    def observe(self, observation: Observation) -> None:
        self.context.observe(observation)

    def act(self, observation: Observation):
        action = act(self.model, [self.context.observation()], self.scores)[0]
        self.context.acted(action)
        return self.controller.from_action(action)

    def report(self) -> dict:
        """The policy score (the chosen action's probability) over the run's decisions: its mean and its
        standard deviation over time, seed 000's stability figure (sigma = 0.031 in its Figure 4)."""
        if not self.scores:
            return {}
        return {"score": {"mean": fmean(self.scores), "sd": pstdev(self.scores), "decisions": len(self.scores)}}
