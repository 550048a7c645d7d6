"""The joint state-intent representation [s_t; embed(I_t)] of eqs. (3) and (4).

embed(I_t) = Σ_k P(I_t = k) · E_k: the belief's probabilities times a
learnable matrix whose rows E_k embed each intent. Policy and value both
take the result. Without a belief (--no-intent) the features are s_t alone,
so the ablation is the same network minus the intent branch. The other
observation keys (action_mask, consistency, kl_weight) are for the
algorithm, not the networks.
"""

from __future__ import annotations

import gymnasium
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn


class IntentFeatures(BaseFeaturesExtractor):
    """embedding: size of embed(I)."""

    def __init__(self, observation_space: gymnasium.spaces.Dict, embedding: int = 16) -> None:
        state = observation_space["state"].shape[0]
        self.intent = "belief" in observation_space.spaces
        super().__init__(observation_space, state + (embedding if self.intent else 0))
        if self.intent:
            self.embedding = nn.Linear(observation_space["belief"].shape[0], embedding, bias=False)  # rows: E_k

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        state = observations["state"].float()
        if not self.intent:
            return state
        return torch.cat([state, self.embedding(observations["belief"].float())], dim=1)
