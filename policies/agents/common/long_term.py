"""The multi-timescale value of section 3.3, eqs. (10)-(13):

    h_i = BiGRU(τ_i)                                            (10)
    α_i = exp(wᵀ tanh(W_h h_i)) / Σ_j exp(wᵀ tanh(W_h h_j))     (11)
    e_long = Σ_i α_i h_i                                        (12)
    V(s_t, e_long) = V_short(s_t) + W_r · e_long + b_r          (13)

τ_1..τ_m are the agent's last m sub-trajectories (View.long_term: segments of SEGMENT states, oldest
first; a segment not yet seen is all zeros and gets no attention). The BiGRU is a single layer of 64 units
each way (the study's default), h_i the two directions' last hidden states side by side (128 numbers, the
study's behaviour encoding size). Only the value takes e_long: the actor is the same as without it, so a
trained agent acts on what it sees now, and the long-term preference shapes its advantages.
"""

from __future__ import annotations

import torch
from torch import nn

from policies.agents.common.masking import MaskedPolicy

SEGMENT = 10  # states per sub-trajectory: the study's window length


class LongTermValue(nn.Module):
    """state_size: the size of a state in a sub-trajectory. units: the BiGRU's hidden units each way."""

    def __init__(self, state_size: int, units: int = 64) -> None:
        super().__init__()
        self.bigru = nn.GRU(state_size, units, batch_first=True, bidirectional=True)  # eq. (10)
        self.W_h = nn.Linear(2 * units, 2 * units, bias=False)  # eq. (11)
        self.w = nn.Linear(2 * units, 1, bias=False)
        self.readout = nn.Linear(2 * units, 1)  # W_r and b_r of eq. (13)

    def embedding(self, trajectories: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """e_long (batch, 2·units) and the attention α (batch, m) of sub-trajectories (batch, m, SEGMENT,
        state); all-zero (unseen) ones get α = 0, and with none seen e_long = 0."""
        batch, m, length, size = trajectories.shape
        _, last = self.bigru(trajectories.reshape(batch * m, length, size))  # last: (2, batch·m, units)
        h = torch.cat([last[0], last[1]], dim=1).reshape(batch, m, -1)
        scores = self.w(torch.tanh(self.W_h(h))).squeeze(-1)
        seen = trajectories.abs().flatten(2).sum(-1) > 0
        scores = scores.masked_fill(~seen, float("-inf"))
        alpha = torch.nan_to_num(torch.softmax(scores, dim=1), nan=0.0)  # a row with nothing seen: all 0
        return (alpha.unsqueeze(-1) * h).sum(dim=1), alpha

    def forward(self, trajectories: torch.Tensor) -> torch.Tensor:
        """W_r · e_long + b_r, shaped like a value (batch, 1)."""
        return self.readout(self.embedding(trajectories)[0])


class MultiTimescalePolicy(MaskedPolicy):
    """MaskedPolicy whose value is eq. (13): V_short (the usual value head) plus the long-term term of the
    observation's "trajectories". long_term_units: the BiGRU's units each way."""

    def __init__(self, *args, long_term_units: int = 64, **kwargs) -> None:
        self.long_term_units = long_term_units
        super().__init__(*args, **kwargs)

    def _build(self, lr_schedule) -> None:
        # Made before the optimizer, which _build creates over every parameter.
        space = self.observation_space["trajectories"]
        self.long_term = LongTermValue(space.shape[-1], self.long_term_units)
        super()._build(lr_schedule)

    def _get_constructor_parameters(self) -> dict:
        return {**super()._get_constructor_parameters(), "long_term_units": self.long_term_units}

    def _long(self, obs) -> torch.Tensor:
        return self.long_term(obs["trajectories"].float())

    def forward(self, obs, deterministic: bool = False):
        actions, values, log_prob = super().forward(obs, deterministic)
        return actions, values + self._long(obs), log_prob

    def evaluate_actions(self, obs, actions):
        values, log_prob, entropy = super().evaluate_actions(obs, actions)
        return values + self._long(obs), log_prob, entropy

    def predict_values(self, obs) -> torch.Tensor:
        return super().predict_values(obs) + self._long(obs)
