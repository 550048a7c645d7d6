"""Uniformly random joint torques: the baseline every learner must beat."""

from __future__ import annotations

import numpy as np

from policies.core import Observation, Policy


class RandomTorques(Policy):
    """Draws each joint's torque uniformly from [-limit, limit]; seeded by reset."""

    def __init__(self, limits) -> None:
        self.limits = np.asarray(limits, dtype=float)
        self._rng = np.random.default_rng(0)

    def reset(self, seed: int) -> None:
        self._rng = np.random.default_rng(seed)

    def act(self, observation: Observation) -> np.ndarray:
        return self._rng.uniform(-self.limits, self.limits)
