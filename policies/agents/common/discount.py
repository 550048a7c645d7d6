"""Consistency-modulated discount (home-assistant study, section 3.3): "when consistency is high, the
discount is increased to strengthen stable memory; when consistency is low, the discount is decreased".

    γ_t = γ_min + (γ − γ_min) · CO_t

with CO_t the belief's consistency index, eq. (14), observed with the state
of step t; the returns and GAE advantages then use γ_t in place of γ.
"""

from __future__ import annotations

import numpy as np
import torch
from stable_baselines3.common.buffers import DictRolloutBuffer


def modulated_discount(consistency: np.ndarray, gamma: float, gamma_min: float) -> np.ndarray:
    return gamma_min + (gamma - gamma_min) * np.clip(consistency, 0.0, 1.0)


def gae(rewards, values, episode_starts, last_values, dones, gammas, gae_lambda):
    """Generalised advantage estimation with a discount per step. Arrays: steps x envs. Returns advantages."""
    advantages = np.zeros_like(rewards)
    last = 0.0
    steps = len(rewards)
    for step in reversed(range(steps)):
        if step == steps - 1:
            next_non_terminal, next_values = 1.0 - dones.astype(np.float32), last_values
        else:
            next_non_terminal, next_values = 1.0 - episode_starts[step + 1], values[step + 1]
        delta = rewards[step] + gammas[step] * next_values * next_non_terminal - values[step]
        last = delta + gammas[step] * gae_lambda * next_non_terminal * last
        advantages[step] = last
    return advantages


class ConsistencyRolloutBuffer(DictRolloutBuffer):
    """A DictRolloutBuffer whose GAE uses γ_t from the observations' "consistency"; gamma_min: γ_min."""

    def __init__(self, *args, gamma_min: float = 0.9, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.gamma_min = gamma_min

    def compute_returns_and_advantage(self, last_values: torch.Tensor, dones: np.ndarray) -> None:
        consistency = self.observations["consistency"].reshape(self.buffer_size, self.n_envs)
        gammas = modulated_discount(consistency, self.gamma, self.gamma_min)
        last = last_values.clone().cpu().numpy().flatten()
        self.advantages = gae(self.rewards, self.values, self.episode_starts, last, dones, gammas, self.gae_lambda)
        self.returns = self.advantages + self.values
