"""Masking of unsafe actions: their logits are pushed to −∞ before the softmax, so the policy neither
samples them nor is trained towards them. The mask is the observation's "action_mask" (1 allowed, 0 not),
per action for Discrete and per dimension, concatenated, for MultiDiscrete."""

from __future__ import annotations

import torch
from stable_baselines3.common.distributions import CategoricalDistribution, MultiCategoricalDistribution
from stable_baselines3.common.policies import MultiInputActorCriticPolicy

MASKED = -1e8


class MaskedPolicy(MultiInputActorCriticPolicy):
    """An actor-critic on Dict observations that honours their action_mask."""

    _mask: torch.Tensor | None = None

    def _with_mask(self, obs, call):
        self._mask = obs.get("action_mask") if isinstance(obs, dict) else None
        try:
            return call()
        finally:
            self._mask = None

    def forward(self, obs, deterministic: bool = False):
        return self._with_mask(obs, lambda: super(MaskedPolicy, self).forward(obs, deterministic))

    def evaluate_actions(self, obs, actions):
        return self._with_mask(obs, lambda: super(MaskedPolicy, self).evaluate_actions(obs, actions))

    def get_distribution(self, obs):
        return self._with_mask(obs, lambda: super(MaskedPolicy, self).get_distribution(obs))

    def _get_action_dist_from_latent(self, latent_pi: torch.Tensor):
        if self._mask is None or not isinstance(self.action_dist, (CategoricalDistribution,
                                                                    MultiCategoricalDistribution)):
            return super()._get_action_dist_from_latent(latent_pi)
        logits = self.action_net(latent_pi).masked_fill(self._mask.reshape(latent_pi.shape[0], -1) < 0.5, MASKED)
        return self.action_dist.proba_distribution(action_logits=logits)
