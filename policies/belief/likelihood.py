"""The observation likelihood P(O | I) of the intent belief: a small network trained by maximum likelihood.

As in the home-assistant study (section 3.1), the multimodal observation is
one vector fed to two fully connected layers that score each intent; a
softmax turns the scores into q(I = k | O). The network is trained by
maximising the log-likelihood of the true intents of logged FMU steps,
i.e. minimising cross-entropy. The filter needs P(O | I), which Bayes' rule
gives up to a factor that does not depend on I:

    P(O | I = k) ∝ q(I = k | O) / P(I = k)

with P(I = k) the intents' frequencies in the training logs (the usual
hybrid network/HMM scaled likelihood). An observation that says nothing
(every modality missing) gets q ≈ P(I), hence a flat likelihood.
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn


class LikelihoodNet(nn.Module):
    """features: input size. intents: K. hidden: units of the first layer.

    mean, std: input standardisation (from the training data), kept with the weights.
    """

    def __init__(self, features: int, intents: int, hidden: int = 64) -> None:
        super().__init__()
        self.layers = nn.Sequential(nn.Linear(features, hidden), nn.ReLU(), nn.Linear(hidden, intents))
        self.register_buffer("mean", torch.zeros(features))
        self.register_buffer("std", torch.ones(features))
        self.register_buffer("prior", torch.full((intents,), 1.0 / intents))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Scores (logits) of each intent."""
        return self.layers((x - self.mean) / self.std)

    @torch.no_grad()
    def posterior(self, x: np.ndarray) -> np.ndarray:
        """q(I | O) for one observation vector or a batch."""
        return torch.softmax(self(torch.as_tensor(x, dtype=torch.float32)), dim=-1).numpy()

    def likelihood(self, x: np.ndarray) -> np.ndarray:
        """P(O | I = k) up to a constant, for one observation vector (in numpy: this runs every tick)."""
        if getattr(self, "_numpy", None) is None:
            first, last = self.layers[0], self.layers[2]
            self._numpy = [t.detach().numpy().astype(np.float64) for t in (
                self.mean, self.std, first.weight, first.bias, last.weight, last.bias, self.prior)]
        mean, std, w1, b1, w2, b2, prior = self._numpy
        scores = np.maximum(w1 @ ((np.asarray(x, dtype=np.float64) - mean) / std) + b1, 0.0) @ w2.T + b2
        q = np.exp(scores - scores.max())
        return q / q.sum() / prior


def fit(x: np.ndarray, y: np.ndarray, intents: int, hidden: int = 64, epochs: int = 100, batch: int = 256,
        lr: float = 1e-3, seed: int = 0, progress=None) -> tuple[LikelihoodNet, list[float]]:
    """Maximum-likelihood fit on (observation, true intent) pairs; returns the network and the loss per epoch.

    x: N x features. y: N intents in 0..K-1. progress: optional callable(epoch, loss).
    """
    torch.manual_seed(seed)
    net = LikelihoodNet(x.shape[1], intents, hidden)
    xt, yt = torch.as_tensor(x, dtype=torch.float32), torch.as_tensor(y, dtype=torch.long)
    net.mean.copy_(xt.mean(dim=0))
    net.std.copy_(xt.std(dim=0).clamp(min=1e-3))
    counts = torch.bincount(yt, minlength=intents).float() + 1.0  # Laplace: no intent has zero prior
    net.prior.copy_(counts / counts.sum())
    optimiser = torch.optim.Adam(net.parameters(), lr=lr)
    generator = torch.Generator().manual_seed(seed)
    losses = []
    for epoch in range(epochs):
        order = torch.randperm(len(xt), generator=generator)
        total = 0.0
        for start in range(0, len(xt), batch):
            index = order[start:start + batch]
            loss = nn.functional.cross_entropy(net(xt[index]), yt[index])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            total += loss.item() * len(index)
        losses.append(total / len(xt))
        if progress:
            progress(epoch, losses[-1])
    net.eval()
    net._numpy = None  # the weights changed
    return net, losses
