"""Random decisions from the controller's decision space: the baseline every learner must beat."""

from __future__ import annotations

import gymnasium

from twin.policy.core import Observation, Policy
from twin.policy.factory import PolicyRequest


class RandomPolicy(Policy):
    """Samples the decision space uniformly; seeded by reset, so runs repeat."""

    def __init__(self, space: gymnasium.Space) -> None:
        self.space = space

    @classmethod
    def make(cls, argument: str, request: PolicyRequest) -> "RandomPolicy":
        """The `twin.policies` factory of `--policy random`."""
        return cls(request.controller.decision_space)

    def reset(self, seed: int) -> None:
        self.space.seed(seed)

    def act(self, observation: Observation):
        return self.space.sample()
