"""Deterministic inference of a trained agent, alone or batched across twins, with the same result.

A matrix product's rounding depends on how many rows it multiplies, so a
policy asked alone and in a batch of twins would answer a hair apart.
Every forward pass here therefore multiplies exactly BATCH rows (padding
the rest): a twin's action is then the same bit for bit whether it is
computed alone, in-process, or in a batch by the policy service. Threads
round too, so every process of a run uses one: the CLI sets it (twin_cli,
OMP_NUM_THREADS, inherited by host processes and environment workers).
"""

from __future__ import annotations

import numpy as np
import torch
from gymnasium import spaces

BATCH = 16


@torch.no_grad()
def act(model, observations: list[dict[str, np.ndarray]], scores: list[float] | None = None) -> list[np.ndarray]:
    """The deterministic actions of a Stable-Baselines3 model for each observation dict. scores, for a
    discrete action space: gets the probability the policy gave each action it chose (seed 000's policy
    score, its decision confidence, Figure 4), from the same forward pass: SB3's _predict is
    get_distribution(obs).get_actions(deterministic), so the actions are the same bit for bit."""
    policy, actions = model.policy, []
    discrete = isinstance(model.action_space, (spaces.Discrete, spaces.MultiDiscrete)) and \
        hasattr(policy, "get_distribution")  # an actor-critic (a Q-network has none)
    for start in range(0, len(observations), BATCH):
        chunk = observations[start:start + BATCH]
        batch = {key: np.zeros((BATCH, *np.shape(value)), dtype=np.float32) for key, value in chunk[0].items()}
        for row, obs in enumerate(chunk):
            for key, value in obs.items():
                batch[key][row] = value
        tensors = {key: torch.as_tensor(value) for key, value in batch.items()}
        if scores is not None and discrete:
            distribution = policy.get_distribution(tensors)
            chosen = distribution.get_actions(deterministic=True)
            scores += torch.exp(distribution.log_prob(chosen))[:len(chunk)].tolist()
            out = chosen.cpu().numpy()[:len(chunk)]
        else:
            out = policy._predict(tensors, deterministic=True).cpu().numpy()[:len(chunk)]
        if isinstance(model.action_space, spaces.Box):
            out = policy.unscale_action(out) if policy.squash_output else np.clip(
                out, model.action_space.low, model.action_space.high)
        actions += list(out)
    return actions

