"""Short-term deviation penalty (home-assistant study, section 3.3, eqs. 7-9).

    δ_t = σ(W_δ · [Δspeech, Δface, Δact]ᵀ + b_δ)                              (7)
    L_bias = α_t · KL[π_θ(a_t | s_t) ‖ π_safe(a_t | s_t)]                    (8)
    α_t = λ_δ · δ_t                                                          (9)

The raw indicators are z-scored within a sliding window and scaled to
[−1, 1] by their largest absolute value there, then mapped by W_δ, b_δ and
the sigmoid (7). As the study's engineering rules say, δ is smoothed by an
exponential average of strength 0.2, raised when the intent belief is
unsure (low consistency), its change is capped at ±10 % a step, and α stays
within [0.1, 2.0]. π_safe is a two-layer MLP cloned from the steps of a
scripted policy that drew no negative feedback (SafePolicy), or, not the
study's, the agent's own network as its warm start left it, frozen
(ClonedSafePolicy).
"""

from __future__ import annotations

import copy
from collections import deque

import gymnasium
import numpy as np
import torch
from torch import nn
from torch.distributions import Categorical, Normal, kl_divergence


def deviation_score(indicators: np.ndarray, weights: np.ndarray, bias: float) -> float:
    """Eq. (7) on normalised indicators in [−1, 1]."""
    return float(1.0 / (1.0 + np.exp(-(np.dot(weights, indicators) + bias))))


def capped(target: float, previous: float, rate: float = 0.1, low: float = 0.1, high: float = 2.0) -> float:
    """The new weight: `target`, moved at most ±rate·previous from `previous`, within [low, high]."""
    return float(np.clip(np.clip(target, previous * (1 - rate), previous * (1 + rate)), low, high))


class DeviationSignal:
    """α_t of eq. (9), tick by tick. lam: λ_δ. weights, bias: W_δ, b_δ (fixed: the study fits them
    offline; ours make a quiet person give δ ≈ 0.12). window: ticks of the normalisation. smoothing: the
    exponential average's strength. bounds: α's range."""

    def __init__(self, lam: float = 1.0, weights=(2.0, 2.0, 2.0), bias: float = -2.0, window: int = 50,
                 smoothing: float = 0.2, rate: float = 0.1, bounds=(0.1, 2.0)) -> None:
        self.lam, self.weights, self.bias = lam, np.asarray(weights, dtype=np.float64), bias
        self.window, self.smoothing, self.rate, self.bounds = window, smoothing, rate, bounds
        self.reset()

    def reset(self) -> None:
        self._history: deque = deque(maxlen=self.window)
        self.delta = deviation_score(np.zeros(len(self.weights)), self.weights, self.bias)
        self.alpha = float(np.clip(self.lam * self.delta, *self.bounds))

    def normalise(self, indicators: np.ndarray) -> np.ndarray:
        """z-score within the window, then scaled to [−1, 1] by the window's largest |z|."""
        self._history.append(np.asarray(indicators, dtype=np.float64))
        history = np.array(self._history)
        z = (history - history.mean(axis=0)) / np.maximum(history.std(axis=0), 1e-6)
        scale = np.maximum(np.abs(z).max(axis=0), 1.0)
        return z[-1] / scale

    def update(self, indicators: np.ndarray, consistency: float = 1.0) -> float:
        """One tick; consistency: the belief's CO_t (1 without a belief). Returns α_t."""
        raw = deviation_score(self.normalise(indicators), self.weights, self.bias)
        self.delta = (1 - self.smoothing) * self.delta + self.smoothing * raw
        unsure = 1.0 + (1.0 - float(np.clip(consistency, 0.0, 1.0)))  # low confidence: lean to the safe policy
        self.alpha = capped(self.lam * self.delta * unsure, self.alpha, self.rate, *self.bounds)
        return self.alpha


class SafePolicy(nn.Module):
    """π_safe: a two-layer MLP from the agent's state to an action distribution of `action_space`
    (Discrete, MultiDiscrete: logits; Box: a Gaussian mean with a fixed standard deviation `std`)."""

    def __init__(self, state_size: int, action_space: gymnasium.Space, hidden: int = 64, std: float = 0.3) -> None:
        super().__init__()
        if isinstance(action_space, gymnasium.spaces.Discrete):
            self.dims, out = [int(action_space.n)], int(action_space.n)
        elif isinstance(action_space, gymnasium.spaces.MultiDiscrete):
            self.dims = [int(n) for n in action_space.nvec]
            out = sum(self.dims)
        else:
            self.dims, out = None, int(np.prod(action_space.shape))
        self.net = nn.Sequential(nn.Linear(state_size, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(),
                                 nn.Linear(hidden, out))
        self.std = std

    def distributions(self, state: torch.Tensor) -> list:
        out = self.net(state)
        if self.dims is None:
            return [Normal(out, torch.full_like(out, self.std))]
        return [Categorical(logits=part) for part in torch.split(out, self.dims, dim=1)]

    def loss(self, state: torch.Tensor, actions: torch.Tensor) -> torch.Tensor:
        """Negative log-likelihood of the demonstrated actions (behaviour cloning)."""
        parts = self.distributions(state)
        if self.dims is None:
            return -parts[0].log_prob(actions).sum(dim=1).mean()
        actions = actions.long().reshape(len(state), -1)
        return -sum(d.log_prob(actions[:, i]) for i, d in enumerate(parts)).mean()

    def kl(self, policy_distribution, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        """KL[π_θ ‖ π_safe] per sample; policy_distribution: a Stable-Baselines3 distribution of the
        observations (π_safe reads their "state")."""
        with torch.no_grad():
            safe = self.distributions(observations["state"].float())
        return _kl(policy_distribution, safe)


class ClonedSafePolicy(nn.Module):
    """π_safe as a frozen copy of the agent's own policy (a Stable-Baselines3 policy) when its warm start
    and DAgger's rounds are done: KL[π_θ ‖ π_clone] keeps PPO near the clone in every state, through the
    same history, embeddings and mask the agent sees. The study's π_safe is the two-layer MLP above."""

    def __init__(self, policy) -> None:
        super().__init__()
        # Not copied: the optimiser (the copy never learns) and the last distribution the policy's action_dist
        # made (a tensor of a graph, which deepcopy refuses)
        optimiser, policy.optimizer = policy.optimizer, None
        last = policy.action_dist.__dict__.pop("distribution", None)
        try:
            self.policy = copy.deepcopy(policy)
        finally:
            policy.optimizer = optimiser
            if last is not None:
                policy.action_dist.distribution = last
        self.policy.set_training_mode(False)
        self.policy.requires_grad_(False)

    def kl(self, policy_distribution, observations: dict[str, torch.Tensor]) -> torch.Tensor:
        """KL[π_θ ‖ π_clone] per sample, π_clone's distribution of the same observations."""
        with torch.no_grad():
            safe = self.policy.get_distribution(observations).distribution
        return _kl(policy_distribution, safe if isinstance(safe, list) else [safe])


def _kl(policy_distribution, safe: list) -> torch.Tensor:
    theta = policy_distribution.distribution
    theta = theta if isinstance(theta, list) else [theta]
    kls = [kl_divergence(t, s) for t, s in zip(theta, safe)]
    return sum(k.sum(dim=1) if k.dim() > 1 else k for k in kls)


def fit_safe_policy(states: np.ndarray, actions: np.ndarray, action_space: gymnasium.Space, epochs: int = 200,
                    seed: int = 0) -> SafePolicy:
    """Behaviour cloning of the safe demonstrations by maximum likelihood."""
    torch.manual_seed(seed)
    policy = SafePolicy(states.shape[1], action_space)
    optimiser = torch.optim.Adam(policy.parameters(), lr=1e-3)
    x = torch.as_tensor(states, dtype=torch.float32)
    y = torch.as_tensor(np.asarray(actions), dtype=torch.float32)
    generator = torch.Generator().manual_seed(seed)
    for _ in range(epochs):
        for index in torch.randperm(len(x), generator=generator).split(256):
            loss = policy.loss(x[index], y[index])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
    policy.eval()
    return policy
