"""MaxEnt IRL with the study's ANN reward (the hallway study, section 4.2.3, Tables 4 and 5).

The network maps a state's features to a reward per action, through dense layers of 64, 28, 64, 128 and
64 ReLU units. The study's output layer is a softmax over the classes; here the reward is the last
layer's linear output r(s, a) and the policy is its softmax, pi(a | s) = exp r(s, a) / Z(s) (Table 4's
output). The study's objective, in its second form,

    L(theta) = - sum_i ( expert_reward_i - log Z_i ),   Z_i = sum_j exp(all_rewards_ij),

is minimised by gradient steps theta_{t+1} = theta_t - eta grad L(theta_t) (we use Adam on minibatches;
the study names only a learning rate). Applying the log-partition to softmax outputs, as the study's
code order suggests, would bound every reward to [0, 1] and flatten the gradient; the linear output is the
MaxEnt reward whose softmax is the study's output.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

LAYERS = (64, 28, 64, 128, 64)  # Tables 4 and 5


class RewardNet(nn.Module):
    """inputs: the feature count; actions: 7 sounds or 3 classes; layers: hidden units (the study's)."""

    def __init__(self, inputs: int, actions: int, layers: tuple[int, ...] = LAYERS) -> None:
        super().__init__()
        self.layers = tuple(layers)
        stack, width = [], inputs
        for units in layers:
            stack += [nn.Linear(width, units), nn.ReLU()]
            width = units
        stack.append(nn.Linear(width, actions))
        self.net = nn.Sequential(*stack)

    def forward(self, states: torch.Tensor) -> torch.Tensor:
        """r(s, a) for every action: (batch, actions)."""
        return self.net(states)


def maxent_nll(rewards: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
    """The study's L(theta) over a batch, as a mean: -(r(s_i, a_i) - log Z_i).

    rewards: (batch, actions) all_rewards; actions: (batch,) the demonstrated action of each state."""
    expert = rewards.gather(1, actions[:, None]).squeeze(1)
    return -(expert - torch.logsumexp(rewards, dim=1)).mean()


class AnnReward:
    """The ANN reward and its optimiser for one fold.

    inputs, actions: as RewardNet; seed: of the initial weights and the minibatches; lr: Adam's
    learning rate (eta); batch: states per gradient step."""

    def __init__(self, inputs: int, actions: int, seed: int = 0, lr: float = 1e-3, batch: int = 512) -> None:
        torch.manual_seed(seed)
        self.net = RewardNet(inputs, actions)
        self.optimiser = torch.optim.Adam(self.net.parameters(), lr=lr)
        self.batch = batch
        self.rng = np.random.default_rng(seed)

    def epoch(self, X: torch.Tensor, y: torch.Tensor, pool: np.ndarray, size: int) -> float:
        """One epoch: `size` rows drawn without replacement from `pool` (an oversampled index set), in
        minibatches; returns the mean objective. X, y: the fold's training features and actions."""
        rows = self.rng.permutation(pool)[:size] if size < len(pool) else self.rng.permutation(pool)
        self.net.train()
        total = 0.0
        for start in range(0, len(rows), self.batch):
            index = torch.from_numpy(rows[start:start + self.batch])
            loss = maxent_nll(self.net(X[index]), y[index])
            self.optimiser.zero_grad()
            loss.backward()
            self.optimiser.step()
            total += loss.item() * len(index)
        return total / len(rows)

    @torch.no_grad()
    def rewards(self, X: torch.Tensor) -> np.ndarray:
        """r(s, a) for every row of X and every action."""
        self.net.eval()
        return torch.cat([self.net(X[i:i + 8192]) for i in range(0, len(X), 8192)]).numpy()
