"""Intent-aware PPO: Stable-Baselines3's PPO with the home-assistant study's mechanisms as options.

- the policy and value take [s_t; embed(I_t)] (eqs. 3, 4; policies.agents.common.features) and honour the
  observation's action mask (policies.agents.common.masking);
- entropy_schedule: the entropy coefficient β̂_t of eq. (17), updated from the policy entropy HS_t of
  eq. (15) before each update;
- safe_policy: the KL penalty α_t · KL[π_θ ‖ π_safe] of eq. (8), α_t from the observation's kl_weight
  (eq. 9, policies.agents.common.safety);
- consistency_discount: γ_min of the consistency-modulated discount (policies.agents.common.discount);
- soft_update: τ of the soft update of section 3.5: the gradient steps train an online copy (the learner),
  whose parameters then move the acting network (the one that collects rollouts, is saved and serves)
  by θ_act ← τ θ_learner + (1 − τ) θ_act after each update. τ = 1 is plain PPO;
- critic_warmup: the updates of the first critic_warmup decisions train the value alone, the action
  distribution held still (not in the study: a policy cloned before it learns starts with a value fitted
  to the demonstrator's returns, not to its own, and its first advantages are noise).

Everything else is PPO as Stable-Baselines3 implements it (Schulman et al. 2017).
"""

from __future__ import annotations

import copy

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3 import PPO
from stable_baselines3.common.utils import explained_variance, polyak_update
from torch.nn import functional as F

from policies.agents.common.discount import ConsistencyRolloutBuffer
from policies.agents.common.entropy import EntropySchedule
from policies.agents.common.masking import MaskedPolicy
from policies.agents.common.safety import ClonedSafePolicy, SafePolicy
from twin.errors import TwinError


class IntentPPO(PPO):
    """env, policy_kwargs and the PPO hyperparameters as in Stable-Baselines3; the policy is MaskedPolicy.

    entropy_schedule: eq. (17) in place of a constant ent_coef. safe_policy: π_safe for eq. (8).
    consistency_discount: γ_min; needs the observation's "consistency" (a belief). soft_update: τ in (0, 1]
    (None: none), see the module's docstring. critic_warmup: decisions (over all envs) whose updates
    train only the value: every parameter the action distribution depends on is left as it is.
    """

    def __init__(self, policy=MaskedPolicy, env=None, entropy_schedule: EntropySchedule | None = None,
                 safe_policy: SafePolicy | ClonedSafePolicy | None = None, consistency_discount: float | None = None,
                 soft_update: float | None = None, critic_warmup: int = 0, **kwargs) -> None:
        if soft_update is not None and not 0.0 < soft_update <= 1.0:
            raise ValueError(f"the soft update's tau must be in (0, 1], got {soft_update}")
        if critic_warmup < 0:
            raise ValueError(f"the critic's warm-up is a number of decisions >= 0, got {critic_warmup}")
        self.critic_warmup = critic_warmup
        self.soft_update = soft_update
        self.learner = None  # the online network of the soft update, made from the acting one at its first update
        if consistency_discount is not None:
            kwargs["rollout_buffer_class"] = ConsistencyRolloutBuffer
            kwargs["rollout_buffer_kwargs"] = {"gamma_min": consistency_discount}
        super().__init__(policy, env, **kwargs)
        self.entropy_schedule = entropy_schedule
        self.safe_policy = safe_policy
        self.consistency_discount = consistency_discount

    def _excluded_save_params(self) -> list[str]:
        # safe_policy is saved on its own (see agents.store); a resumed run's learner starts from the acting network
        return [*super()._excluded_save_params(), "safe_policy", "learner"]

    @th.no_grad()
    def rollout_entropy(self) -> float:
        """HS_t of eq. (15) over the states of the last rollout."""
        entropies = []
        for batch in self.rollout_buffer.get(self.batch_size):
            entropy = self.policy.get_distribution(batch.observations).entropy()
            entropies.append(entropy.mean().item())
        return float(np.mean(entropies))

    def train(self) -> None:
        if self.safe_policy is None and "kl_weight" in getattr(self.observation_space, "spaces", {}):
            # an agent made with the KL term that lost its π_safe would learn without eq. (8), and say nothing
            raise TwinError("this agent learns with the KL term of eq. (8) (its observation has kl_weight) but has "
                            "no pi_safe: attach it (agents.store.load_safe_policy) before it learns")
        if self.entropy_schedule is not None:
            entropy = self.rollout_entropy()
            self.ent_coef = self.entropy_schedule.update(entropy)
            self.logger.record("train/policy_entropy", entropy)
        self.logger.record("train/ent_coef", self.ent_coef)
        self.logger.record("train/value_only", int(self.value_only))
        if self.soft_update is None:
            self._train()
            return
        if self.learner is None:
            self.learner = copy.deepcopy(self.policy)
        acting, self.policy = self.policy, self.learner
        try:
            held = {id(p) for p in self._train()}
        finally:
            self.policy = acting
        # In the critic's warm-up the held parameters are not averaged either: (1 − τ)θ + τθ need not round to θ
        pairs = [(learnt, act) for learnt, act in zip(self.learner.parameters(), self.policy.parameters())
                 if id(learnt) not in held]
        polyak_update([learnt for learnt, _ in pairs], [act for _, act in pairs], self.soft_update)

    @property
    def value_only(self) -> bool:
        """Whether this update is one of the critic's warm-up (it trains the value alone)."""
        return self.num_timesteps <= self.critic_warmup

    def _action_parameters(self, observations, actions) -> list[th.nn.Parameter]:
        """The parameters the log-probability of `actions` depends on (found by autograd, so shared feature
        extractors, history encoders and embeddings count, whatever the policy class; draws no random
        numbers, so the update's minibatches are those it would have had)."""
        parameters = [p for p in self.policy.parameters() if p.requires_grad]
        log_prob = self.policy.get_distribution(observations).log_prob(actions)
        grads = th.autograd.grad(log_prob.sum(), parameters, allow_unused=True)
        return [p for p, g in zip(parameters, grads) if g is not None]

    def _train(self) -> list[th.nn.Parameter]:
        """Stable-Baselines3's PPO.train with the KL penalty of eq. (8) added to the loss; in the critic's
        warm-up, the value loss alone, the action parameters' gradients dropped (Adam skips them). Returns
        the parameters it held (none outside the warm-up)."""
        self.policy.set_training_mode(True)
        self._update_learning_rate(self.policy.optimizer)
        clip_range = self.clip_range(self._current_progress_remaining)
        if self.clip_range_vf is not None:
            clip_range_vf = self.clip_range_vf(self._current_progress_remaining)

        entropy_losses, pg_losses, value_losses, kl_losses, clip_fractions = [], [], [], [], []
        continue_training = True
        value_only, held = self.value_only, []
        for _ in range(self.n_epochs):
            approx_kl_divs = []
            for rollout_data in self.rollout_buffer.get(self.batch_size):
                actions = rollout_data.actions
                if isinstance(self.action_space, spaces.Discrete):
                    actions = rollout_data.actions.long().flatten()

                if value_only and not held:
                    held = self._action_parameters(rollout_data.observations, actions)
                values, log_prob, entropy = self.policy.evaluate_actions(rollout_data.observations, actions)
                values = values.flatten()
                advantages = rollout_data.advantages
                if self.normalize_advantage and len(advantages) > 1:
                    advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)

                ratio = th.exp(log_prob - rollout_data.old_log_prob)
                policy_loss_1 = advantages * ratio
                policy_loss_2 = advantages * th.clamp(ratio, 1 - clip_range, 1 + clip_range)
                policy_loss = -th.min(policy_loss_1, policy_loss_2).mean()
                pg_losses.append(policy_loss.item())
                clip_fractions.append(th.mean((th.abs(ratio - 1) > clip_range).float()).item())

                if self.clip_range_vf is None:
                    values_pred = values
                else:
                    values_pred = rollout_data.old_values + th.clamp(values - rollout_data.old_values,
                                                                     -clip_range_vf, clip_range_vf)
                value_loss = F.mse_loss(rollout_data.returns, values_pred)
                value_losses.append(value_loss.item())

                entropy_loss = -th.mean(-log_prob) if entropy is None else -th.mean(entropy)
                entropy_losses.append(entropy_loss.item())

                loss = policy_loss + self.ent_coef * entropy_loss + self.vf_coef * value_loss
                if value_only:
                    loss = self.vf_coef * value_loss
                elif self.safe_policy is not None:
                    obs = rollout_data.observations
                    kl = self.safe_policy.kl(self.policy.get_distribution(obs), obs)
                    kl_loss = (obs["kl_weight"].flatten() * kl).mean()  # eq. (8), α_t per sample
                    kl_losses.append(kl_loss.item())
                    loss = loss + kl_loss

                with th.no_grad():
                    log_ratio = log_prob - rollout_data.old_log_prob
                    approx_kl_div = th.mean((th.exp(log_ratio) - 1) - log_ratio).cpu().numpy()
                    approx_kl_divs.append(approx_kl_div)
                if self.target_kl is not None and approx_kl_div > 1.5 * self.target_kl:
                    continue_training = False
                    break

                self.policy.optimizer.zero_grad()
                loss.backward()
                for parameter in held:
                    parameter.grad = None
                th.nn.utils.clip_grad_norm_(self.policy.parameters(), self.max_grad_norm)
                self.policy.optimizer.step()

            self._n_updates += 1
            if not continue_training:
                break

        explained_var = explained_variance(self.rollout_buffer.values.flatten(), self.rollout_buffer.returns.flatten())
        self.logger.record("train/entropy_loss", np.mean(entropy_losses))
        self.logger.record("train/policy_gradient_loss", np.mean(pg_losses))
        self.logger.record("train/value_loss", np.mean(value_losses))
        if kl_losses:
            self.logger.record("train/safe_kl_loss", np.mean(kl_losses))
        self.logger.record("train/approx_kl", np.mean(approx_kl_divs))
        self.logger.record("train/clip_fraction", np.mean(clip_fractions))
        self.logger.record("train/loss", loss.item())
        self.logger.record("train/explained_variance", explained_var)
        if hasattr(self.policy, "log_std"):
            self.logger.record("train/std", th.exp(self.policy.log_std).mean().item())
        self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
        self.logger.record("train/clip_range", clip_range)
        return held
