"""The joint state-intent representation [s_t; embed(I_t)] of eqs. (3) and (4), with the interaction history.

embed(I_t) = Σ_k P(I_t = k) · E_k: the belief's probabilities times a
learnable matrix whose rows E_k embed each intent. Policy and value both
take the result. Without a belief (--no-intent) the features are s_t alone,
so the ablation is the same network minus the intent branch. With a
"history" (the last states, View.history), a GRU encoder compresses it into
a fixed-size summary h (its last hidden state; section 3.1: "a sliding window
mechanism ... with a window length of 10. A GRU encoder is employed to
compress it into a fixed-dimensional state summary"), and the features are
[s_t; embed(I_t); h]. With the "previous_action" (View.previous_action) the
previous decision's embedding ψ(a) = W_a · one_hot(a) (eq. 1, W_a learnable)
is appended too. The other observation keys (action_mask, consistency,
kl_weight) are for the algorithm, not the networks.
"""

from __future__ import annotations

import gymnasium
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn


class IntentFeatures(BaseFeaturesExtractor):
    """embedding: size of embed(I). history_units: size of the history's summary h (the GRU's hidden state).
    action_units: size of ψ(a)."""

    def __init__(self, observation_space: gymnasium.spaces.Dict, embedding: int = 16, history_units: int = 64,
                 action_units: int = 16) -> None:
        state = observation_space["state"].shape[0]
        self.intent = "belief" in observation_space.spaces
        self.history = "history" in observation_space.spaces
        self.previous_action = "previous_action" in observation_space.spaces
        super().__init__(observation_space, state + (embedding if self.intent else 0)
                         + (history_units if self.history else 0) + (action_units if self.previous_action else 0))
        if self.intent:
            self.embedding = nn.Linear(observation_space["belief"].shape[0], embedding, bias=False)  # rows: E_k
        if self.history:
            self.encoder = nn.GRU(observation_space["history"].shape[1], history_units, batch_first=True)
        if self.previous_action:  # the weight is W_a of eq. (1)
            self.action_embedding = nn.Linear(observation_space["previous_action"].shape[0], action_units, bias=False)

    def forward(self, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        parts = [observations["state"].float()]
        if self.intent:
            parts.append(self.embedding(observations["belief"].float()))
        if self.history:
            _, last = self.encoder(observations["history"].float())  # last: (1, batch, units)
            parts.append(last[0])
        if self.previous_action:
            parts.append(self.action_embedding(observations["previous_action"].float()))
        return parts[0] if len(parts) == 1 else torch.cat(parts, dim=1)
