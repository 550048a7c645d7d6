"""Warm start: the agent's own policy cloned from the scripted policy's demonstrations before it learns.

Learning from demonstration (the hallway study's first learner) gives a
reinforcement learner a start that already does the task, so that a short
run improves a working policy instead of searching for a sparse reward from
nothing: in reaching the random arm touches about one target in two
episodes, the scripted one 67 of 67. The whole policy is fitted — intent
features with their embeddings Eₖ, the network, and PPO's state-independent
log standard deviation — by maximum likelihood of the demonstrated actions
under the policy's own distribution; the value function is left to RL.
"""

from __future__ import annotations

import numpy as np
import torch

from policies.agents.common.masking import MASKED


def log_likelihood(model, observations: dict[str, torch.Tensor], actions: torch.Tensor) -> torch.Tensor:
    """log π(a | o) per sample under a Stable-Baselines3 PPO or SAC model's policy."""
    policy = model.policy
    if hasattr(policy, "evaluate_actions"):  # PPO's actor-critic
        return policy.evaluate_actions(observations, actions)[1]
    actor = policy.actor  # SAC: a tanh-squashed Gaussian, so demonstrated actions must lie inside (−1, 1)
    mean, log_std, _ = actor.get_action_dist_params(observations)
    return actor.action_dist.proba_distribution(mean, log_std).log_prob(actions.clamp(-0.99, 0.99))


def policy_parameters(model) -> list[torch.nn.Parameter]:
    return list(model.policy.actor.parameters() if hasattr(model.policy, "actor") else model.policy.parameters())


def warm_start(model, observations: dict[str, np.ndarray], actions: np.ndarray, epochs: int = 100,
               batch_size: int = 256, learning_rate: float = 1e-3, seed: int = 0) -> float:
    """Behaviour cloning of (observation, action) pairs into model's policy; returns the final mean
    negative log-likelihood. Pairs whose action the policy cannot take (masked) are left out."""
    obs = {key: torch.as_tensor(value, dtype=torch.float32) for key, value in observations.items()}
    acts = torch.as_tensor(np.asarray(actions))
    parameters = policy_parameters(model)
    optimiser = torch.optim.Adam(parameters, lr=learning_rate)
    generator = torch.Generator().manual_seed(seed)
    model.policy.set_training_mode(True)
    loss = torch.tensor(float("nan"))
    for _ in range(epochs):
        for index in torch.randperm(len(acts), generator=generator).split(batch_size):
            log_prob = log_likelihood(model, {key: value[index] for key, value in obs.items()}, acts[index])
            log_prob = log_prob[log_prob > MASKED / 2]
            if not len(log_prob):
                continue
            loss = -log_prob.mean()
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
    model.policy.set_training_mode(False)
    return float(loss.detach())
