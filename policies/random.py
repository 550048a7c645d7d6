"""Random decisions from the controller's decision space: the baseline every learner must beat."""

from __future__ import annotations

import gymnasium

from policies.core import Observation, Policy


class RandomPolicy(Policy):
    """Samples the decision space uniformly; seeded by reset, so runs repeat."""

    def __init__(self, space: gymnasium.Space) -> None:
        self.space = space

    def reset(self, seed: int) -> None:
        self.space.seed(seed)

    def act(self, observation: Observation):
        return self.space.sample()
