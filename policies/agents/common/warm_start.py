"""Warm start: the agent cloned from the scripted policy's demonstrations before it learns.

Learning from demonstration (the hallway study's first learner) gives a
reinforcement learner a start that already does the task, so that a short
run improves a working policy instead of searching for a sparse reward from
nothing: in reaching the random arm touches about one target in two
episodes, the scripted one 67 of 67.

The policy is fitted to the demonstrated actions (the mean or squashed mean
of a Gaussian by least squares, a categorical by maximum likelihood; intent
features and their embeddings Eₖ included) and the value function — PPO's
V(s), SAC's critics Q(s, a) — to the demonstrations' discounted returns, so
that the first advantages mean something: with a random critic the first
updates undo the clone. The spread of exploration is set, not cloned: a
scripted policy is deterministic, and PPO's probability ratios under a
clone's near-zero standard deviation turn every small step of the mean into
a clipped one.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import gymnasium
import numpy as np
import torch
from torch.nn import functional as F

from policies.agents.common.masking import MASKED

PPO_STD = 0.1  # PPO's Gaussian after the clone, in units of the action range [−1, 1]
EPOCHS = 100  # passes over the demonstrations


def _is_sac(model) -> bool:
    return hasattr(model, "critic_target")


def _losses(model, obs: dict[str, torch.Tensor], actions: torch.Tensor, returns: torch.Tensor) -> torch.Tensor:
    policy = model.policy
    continuous = isinstance(model.action_space, gymnasium.spaces.Box)
    if not _is_sac(model):  # PPO's actor-critic
        distribution = policy.get_distribution(obs)
        if continuous:
            action_loss = ((distribution.distribution.mean - actions) ** 2).sum(dim=1).mean()
        else:
            log_prob = distribution.log_prob(actions)
            log_prob = log_prob[log_prob > MASKED / 2]  # a demonstrated action the mask forbids is left out
            action_loss = -log_prob.mean() if len(log_prob) else torch.zeros(())
        return action_loss + F.mse_loss(policy.predict_values(obs).flatten(), returns)
    # SAC: a tanh-squashed Gaussian actor and twin critics
    action_loss = ((model.actor(obs, deterministic=True) - actions) ** 2).sum(dim=1).mean()
    value_loss = sum(F.mse_loss(q.flatten(), returns) for q in model.critic(obs, actions))
    return action_loss + value_loss


def warm_start(model, observations: dict[str, np.ndarray], actions: np.ndarray, returns: np.ndarray,
               epochs: int = EPOCHS, batch_size: int = 256, learning_rate: float = 1e-3, seed: int = 0,
               on_epoch: Callable[[int, int], None] | None = None) -> float:
    """Clones (observation, action, return) triples into a Stable-Baselines3 PPO or SAC model; returns the
    final minibatch loss (action error plus value error). on_epoch(done, epochs) is called after each epoch,
    for progress: with the full home method's networks an epoch takes seconds."""
    obs = {key: torch.as_tensor(value, dtype=torch.float32) for key, value in observations.items()}
    acts = torch.as_tensor(np.asarray(actions))
    if isinstance(model.action_space, gymnasium.spaces.Box):
        acts = acts.float()
    targets = torch.as_tensor(np.asarray(returns), dtype=torch.float32)
    sac = _is_sac(model)
    parameters = [*model.actor.parameters(), *model.critic.parameters()] if sac else list(model.policy.parameters())
    optimiser = torch.optim.Adam(parameters, lr=learning_rate)
    generator = torch.Generator().manual_seed(seed)
    model.policy.set_training_mode(True)
    loss = torch.zeros(())
    for epoch in range(epochs):
        for index in torch.randperm(len(acts), generator=generator).split(batch_size):
            loss = _losses(model, {key: value[index] for key, value in obs.items()}, acts[index], targets[index])
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
        if on_epoch is not None:
            on_epoch(epoch + 1, epochs)
    model.policy.set_training_mode(False)
    with torch.no_grad():
        if sac:
            model.critic_target.load_state_dict(model.critic.state_dict())
        elif hasattr(model.policy, "log_std"):
            model.policy.log_std.fill_(math.log(PPO_STD))
    return float(loss.detach())
