"""Intent-aware SAC: Stable-Baselines3's SAC (Haarnoja et al. 2018) on [s_t; embed(I_t)].

Actor and critics each take the joint state-intent features of eqs. (3) and
(4) (policies.agents.common.features). The temperature is SAC's own
automatic tuning, started at the Reacher study's initial α = 1.0. The
study's PPO mechanisms (eq. 17 entropy schedule, eq. 8 KL penalty,
consistency discount) are PPO's; SAC has its own entropy regulation.
"""

from __future__ import annotations

from stable_baselines3 import SAC


class IntentSAC(SAC):
    """env and SAC's hyperparameters as in Stable-Baselines3."""

    def __init__(self, policy="MultiInputPolicy", env=None, **kwargs) -> None:
        super().__init__(policy, env, **kwargs)
