"""The study's mechanisms, each against its formula: eq. 17, eqs. 7-9, masking, the consistency discount,
the intent embedding, and inference that answers the same alone or batched."""

import math

import gymnasium
import numpy as np
import pytest
import torch
from stable_baselines3.common.buffers import DictRolloutBuffer

from policies.agents.common.discount import ConsistencyRolloutBuffer, gae, modulated_discount
from policies.agents.common.entropy import EntropySchedule, default_target, entropy_coefficient
from policies.agents.common.features import IntentFeatures
from policies.agents.common.inference import BATCH, act
from policies.agents.common.safety import DeviationSignal, SafePolicy, capped, deviation_score, fit_safe_policy
from policies.agents.common.warm_start import warm_start

Box = gymnasium.spaces.Box


# --- eq. (17): adaptive entropy coefficient ---------------------------------------------------------------

def test_entropy_coefficient_is_eq_17():
    for smoothed, target, chi in [(1.0, 0.5, 5.0), (0.2, 0.5, 5.0), (0.5, 0.5, 2.0), (3.0, 1.0, 0.5)]:
        expected = min(max(0.05 / (1 + math.exp(chi * (smoothed - target))), 1e-4), 0.05)
        assert entropy_coefficient(smoothed, target, chi, 1e-4, 0.05) == pytest.approx(expected, rel=1e-12)
    assert entropy_coefficient(0.5, 0.5, 5.0, 1e-4, 0.05) == pytest.approx(0.025)  # at the target: half of max


def test_entropy_coefficient_falls_above_the_target_and_stays_within_its_bounds():
    values = [entropy_coefficient(h, 1.0, 5.0, 1e-3, 0.05) for h in np.linspace(-2, 10, 50)]
    assert all(a >= b for a, b in zip(values, values[1:]))
    assert values[0] == pytest.approx(0.05, rel=1e-3) and values[-1] == 1e-3  # clipped to beta_min
    assert entropy_coefficient(1e6, 0.0, 5.0, 1e-3, 0.05) == 1e-3  # no overflow far above the target


def test_entropy_schedule_smooths_the_rollout_entropy():
    schedule = EntropySchedule(target=1.0, smoothing=0.5)
    schedule.update(2.0)
    assert schedule.smoothed == 2.0
    beta = schedule.update(0.0)
    assert schedule.smoothed == 1.0 and beta == pytest.approx(schedule.high / 2)


def test_default_entropy_target_is_half_the_largest_discrete_entropy():
    assert default_target(gymnasium.spaces.Discrete(21)) == pytest.approx(0.5 * math.log(21))
    assert default_target(gymnasium.spaces.MultiDiscrete([7, 5])) == pytest.approx(0.5 * math.log(35))


# --- eqs. (7)-(9): deviation signal and KL penalty --------------------------------------------------------

def test_deviation_score_is_the_sigmoid_of_eq_7():
    w, x = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.1, -1.0])
    assert deviation_score(x, w, 0.2) == pytest.approx(1 / (1 + math.exp(-(w @ x + 0.2))))


def test_weight_change_is_capped_at_ten_percent_and_kept_within_its_range():
    assert capped(5.0, 1.0) == pytest.approx(1.1)
    assert capped(0.0, 1.0) == pytest.approx(0.9)
    assert capped(1.05, 1.0) == pytest.approx(1.05)
    assert capped(5.0, 1.95) == 2.0 and capped(0.0, 0.105) == 0.1


def test_deviation_signal_rises_on_a_deviation_by_at_most_ten_percent_a_tick():
    signal = DeviationSignal(lam=1.0)
    quiet = [signal.update(np.zeros(3)) for _ in range(30)]
    assert max(quiet) - min(quiet) < 1e-12  # a quiet person: alpha does not move
    before = signal.alpha
    alphas = [before] + [signal.update(np.array([1.0, 1.0, 1.0])) for _ in range(10)]
    assert alphas[1] > before
    assert all(b <= a * 1.1 + 1e-12 for a, b in zip(alphas, alphas[1:]))
    assert all(0.1 <= a <= 2.0 for a in alphas)


def test_an_unsure_belief_leans_harder_on_the_safe_policy():
    sure, unsure = DeviationSignal(lam=1.0), DeviationSignal(lam=1.0)
    for _ in range(40):
        sure.update(np.zeros(3), consistency=1.0)
        unsure.update(np.zeros(3), consistency=0.2)
    assert unsure.alpha > sure.alpha


def test_safe_policy_clones_demonstrations_and_its_kl_is_zero_against_itself():
    rng = np.random.default_rng(0)
    states = rng.normal(size=(2000, 4)).astype(np.float32)
    actions = (states[:, 0] > 0).astype(np.int64)  # the safe action: 1 when the first feature is positive
    space = gymnasium.spaces.Discrete(2)
    safe = fit_safe_policy(states, actions, space, epochs=20)
    with torch.no_grad():
        predicted = safe.distributions(torch.as_tensor(states))[0].probs.argmax(dim=1).numpy()
    assert np.mean(predicted == actions) > 0.95

    class Same:  # a Stable-Baselines3 distribution wrapping the same categorical
        distribution = safe.distributions(torch.as_tensor(states[:8]))[0]

    np.testing.assert_allclose(safe.kl(Same, {"state": torch.as_tensor(states[:8])}).detach().numpy(), 0.0, atol=1e-6)


def test_safe_policy_kl_for_torques_is_the_gaussian_kl():
    space = Box(-1.0, 1.0, (2,), np.float32)
    safe = SafePolicy(3, space, std=0.3)
    state = torch.zeros(1, 3)

    class Theta:
        distribution = torch.distributions.Normal(safe.net(state).detach() + 0.6, torch.full((1, 2), 0.3))

    # KL of two Gaussians with equal sigma: (mu1 - mu2)^2 / (2 sigma^2) per dimension
    assert safe.kl(Theta, {"state": state}).item() == pytest.approx(2 * 0.6**2 / (2 * 0.3**2), rel=1e-5)


def test_a_cloned_safe_policy_is_the_agent_frozen_and_its_kl_the_categorical_kl(tmp_path):
    from policies.agents.common.safety import ClonedSafePolicy
    from policies.agents.store import load_safe_policy, save_safe_policy

    model = _ppo(gymnasium.spaces.Discrete(5))
    obs = {"state": torch.randn(8, 6), "action_mask": torch.ones(8, 5)}
    safe = ClonedSafePolicy(model.policy)
    assert model.policy.optimizer is not None and safe.policy.optimizer is None  # the copy has none
    assert not any(p.requires_grad for p in safe.policy.parameters())
    torch.testing.assert_close(safe.kl(model.policy.get_distribution(obs), obs), torch.zeros(8))
    with torch.no_grad():  # the agent learns on; its clone stays as it was
        model.policy.action_net.bias += torch.tensor([1.0, 0.0, -1.0, 0.5, 0.0])
    p = model.policy.get_distribution(obs).distribution.probs
    q = safe.policy.get_distribution(obs).distribution.probs
    torch.testing.assert_close(safe.kl(model.policy.get_distribution(obs), obs), (p * (p / q).log()).sum(1))
    assert torch.all(safe.kl(model.policy.get_distribution(obs), obs) > 0)
    save_safe_policy(safe, tmp_path)
    loaded = load_safe_policy(tmp_path, model)  # the model's structure, the clone's weights
    torch.testing.assert_close(loaded.policy.get_distribution(obs).distribution.probs, q)


# --- consistency-modulated discount -----------------------------------------------------------------------

def test_modulated_discount_runs_from_gamma_min_to_gamma():
    np.testing.assert_allclose(modulated_discount(np.array([0.0, 0.5, 1.0, 1.7]), 0.99, 0.9),
                               [0.9, 0.945, 0.99, 0.99])


def _buffers(consistency, size=64, envs=2):
    space = gymnasium.spaces.Dict({"state": Box(-1, 1, (3,), np.float32), "consistency": Box(0, 1, (1,), np.float32)})
    args = (size, space, gymnasium.spaces.Discrete(3))
    plain = DictRolloutBuffer(*args, gamma=0.99, gae_lambda=0.95, n_envs=envs)
    modulated = ConsistencyRolloutBuffer(*args, gamma=0.99, gae_lambda=0.95, n_envs=envs, gamma_min=0.5)
    rng = np.random.default_rng(1)
    for step in range(size):
        obs = {"state": rng.normal(size=(envs, 3)).astype(np.float32),
               "consistency": np.full((envs, 1), consistency(step), np.float32)}
        kwargs = dict(action=rng.integers(0, 3, (envs, 1)), reward=rng.normal(size=envs).astype(np.float32),
                      episode_start=(rng.random(envs) < 0.05).astype(np.float32),
                      value=torch.as_tensor(rng.normal(size=envs)), log_prob=torch.zeros(envs))
        plain.add(obs, **kwargs)
        modulated.add(obs, **kwargs)
    last, dones = torch.as_tensor(rng.normal(size=envs)), np.array([False, True])
    plain.compute_returns_and_advantage(last, dones)
    modulated.compute_returns_and_advantage(last, dones)
    return plain, modulated


def test_full_consistency_gives_stable_baselines3s_gae():
    plain, modulated = _buffers(lambda step: 1.0)
    np.testing.assert_allclose(modulated.advantages, plain.advantages, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(modulated.returns, plain.returns, rtol=1e-5, atol=1e-6)


def test_low_consistency_shortens_the_horizon():
    plain, modulated = _buffers(lambda step: 0.0 if step % 2 else 0.4)
    assert not np.allclose(modulated.advantages, plain.advantages)
    # one step by hand: delta_t = r_t + gamma_t V_{t+1} (1 - start_{t+1}) - V_t
    rewards, values, starts = modulated.rewards, modulated.values, modulated.episode_starts
    gammas = modulated_discount(modulated.observations["consistency"].reshape(64, 2), 0.99, 0.5)
    last = modulated.advantages[-1]
    t = 10
    assert gammas[t, 0] == pytest.approx(0.5 + 0.49 * 0.4)
    expected = rewards[t] + gammas[t] * values[t + 1] * (1 - starts[t + 1]) - values[t] \
        + gammas[t] * 0.95 * (1 - starts[t + 1]) * modulated.advantages[t + 1]
    np.testing.assert_allclose(modulated.advantages[t], expected, rtol=1e-5)
    assert np.isfinite(last).all()


def test_gae_with_one_step_is_the_td_error():
    adv = gae(np.array([[1.0]]), np.array([[0.5]]), np.array([[1.0]]), np.array([2.0]), np.array([False]),
              np.array([[0.9]]), 0.95)
    assert adv[0, 0] == pytest.approx(1.0 + 0.9 * 2.0 - 0.5)


# --- [s; embed(I)] ----------------------------------------------------------------------------------------

def test_intent_features_are_the_state_and_the_belief_weighted_embedding():
    space = gymnasium.spaces.Dict({"state": Box(-np.inf, np.inf, (4,), np.float32),
                                   "belief": Box(0, 1, (3,), np.float32)})
    features = IntentFeatures(space, embedding=5)
    assert features.features_dim == 9
    state, belief = torch.randn(2, 4), torch.tensor([[0.2, 0.5, 0.3], [1.0, 0.0, 0.0]])
    out = features({"state": state, "belief": belief})
    E = features.embedding.weight.T  # rows E_k
    torch.testing.assert_close(out[:, :4], state)
    torch.testing.assert_close(out[:, 4:], belief @ E)  # sum_k P(I = k) E_k
    torch.testing.assert_close(out[1, 4:], E[0])


def test_without_intent_the_features_are_the_state_alone():
    space = gymnasium.spaces.Dict({"state": Box(-np.inf, np.inf, (4,), np.float32)})
    features = IntentFeatures(space)
    state = torch.randn(3, 4)
    assert features.features_dim == 4
    torch.testing.assert_close(features({"state": state}), state)


# --- masking and inference --------------------------------------------------------------------------------

class _Env(gymnasium.Env):
    def __init__(self, action_space):
        self.observation_space = gymnasium.spaces.Dict({"state": Box(-1, 1, (6,), np.float32),
                                                        "action_mask": Box(0, 1, (5,), np.float32)})
        self.action_space = action_space

    def reset(self, *, seed=None, options=None):
        return self.observation_space.sample(), {}

    def step(self, action):
        return self.observation_space.sample(), 0.0, False, False, {}


class _KLEnv(_Env):
    """An agent's env with the KL term's weight in its observation (AgentContext with a DeviationSignal)."""

    def __init__(self, action_space):
        super().__init__(action_space)
        self.observation_space = gymnasium.spaces.Dict({**self.observation_space.spaces,
                                                        "kl_weight": Box(0, np.inf, (1,), np.float32)})


def test_an_agent_with_the_kl_term_but_no_safe_policy_refuses_to_learn():
    from policies.agents.ppo.ppo import IntentPPO
    from twin.errors import TwinError

    model = IntentPPO(env=_KLEnv(gymnasium.spaces.Discrete(5)), n_steps=32, batch_size=32, seed=0, device="cpu",
                      policy_kwargs={"features_extractor_class": IntentFeatures})
    with pytest.raises(TwinError, match="learns with the KL term of eq. \\(8\\) .* but has no pi_safe"):
        model.learn(32)


def _ppo(action_space):
    from policies.agents.ppo.ppo import IntentPPO

    return IntentPPO(env=_Env(action_space), n_steps=32, batch_size=32, seed=0, device="cpu",
                     policy_kwargs={"features_extractor_class": IntentFeatures})


def test_masked_actions_have_zero_probability_and_are_never_chosen():
    model = _ppo(gymnasium.spaces.Discrete(5))
    mask = np.array([[0, 1, 0, 1, 0]] * 64, dtype=np.float32)
    obs = {"state": torch.randn(64, 6), "action_mask": torch.as_tensor(mask)}
    distribution = model.policy.get_distribution(obs)
    probs = distribution.distribution.probs.detach().numpy()
    assert np.all(probs[:, [0, 2, 4]] == 0.0) and np.allclose(probs.sum(axis=1), 1.0)
    actions, _, log_prob = model.policy(obs)
    assert set(actions.numpy().tolist()) <= {1, 3}
    _, log_prob_masked, _ = model.policy.evaluate_actions(obs, torch.zeros(64, dtype=torch.long))
    assert (log_prob_masked < -1e6).all()


def test_masking_applies_per_dimension_of_a_multi_discrete_action():
    model = _ppo(gymnasium.spaces.MultiDiscrete([3, 2]))
    mask = np.array([[1, 0, 0, 0, 1]] * 16, dtype=np.float32)  # first dimension: only 0; second: only 1
    for _ in range(5):
        actions, _, _ = model.policy({"state": torch.randn(16, 6), "action_mask": torch.as_tensor(mask)})
        assert (actions.numpy() == [0, 1]).all()


def test_inference_answers_the_same_alone_and_in_a_batch():
    model = _ppo(gymnasium.spaces.Discrete(5))
    rng = np.random.default_rng(3)
    observations = [{"state": rng.normal(size=6).astype(np.float32), "action_mask": np.ones(5, np.float32)}
                    for _ in range(BATCH + 5)]
    together = act(model, observations)
    alone = [act(model, [o])[0] for o in observations]
    assert [int(a) for a in together] == [int(a) for a in alone]
    # continuous actions, compared bit for bit
    from policies.agents.sac.sac import IntentSAC

    class Continuous(_Env):
        def __init__(self):
            super().__init__(Box(-1.0, 1.0, (4,), np.float32))
            self.observation_space = gymnasium.spaces.Dict({"state": Box(-1, 1, (6,), np.float32)})

    sac = IntentSAC(env=Continuous(), seed=0, device="cpu", learning_starts=10)
    obs = [{"state": rng.normal(size=6).astype(np.float32)} for _ in range(7)]
    batched, single = act(sac, obs), [act(sac, [o])[0] for o in obs]
    assert all(np.array_equal(a, b) for a, b in zip(batched, single))
    assert all(np.all(np.abs(a) <= 1.0) for a in batched)


# --- warm start -------------------------------------------------------------------------------------------

def test_discounted_returns_sum_the_rewards_ahead():
    from policies.agents.common.demonstrations import discounted_returns

    np.testing.assert_allclose(discounted_returns(np.array([1.0, 0.0, 2.0]), 0.5), [1.5, 1.0, 2.0])


def _demonstrations(rng, count=2048):
    """States, the torques a 'scripted policy' answers them with, and a return that depends on the state."""
    state = rng.uniform(-1, 1, (count, 6)).astype(np.float32)
    actions = np.tanh(state[:, :4] * 1.5 - 0.5 * state[:, 2:]).astype(np.float32)
    return state, actions, (state[:, 0] - state[:, 5]).astype(np.float32)


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_warm_start_clones_the_demonstrated_torques_and_their_returns_into_the_agent(algo):
    from policies.agents.ppo.ppo import IntentPPO
    from policies.agents.sac.sac import IntentSAC

    env = _Env(Box(-1.0, 1.0, (4,), np.float32))
    env.observation_space = gymnasium.spaces.Dict({"state": Box(-1, 1, (6,), np.float32)})
    kwargs = {"seed": 0, "device": "cpu", "policy_kwargs": {"features_extractor_class": IntentFeatures}}
    model = (IntentPPO(env=env, n_steps=32, batch_size=32, **kwargs) if algo == "ppo"
             else IntentSAC(env=env, learning_starts=10, **kwargs))
    state, actions, returns = _demonstrations(np.random.default_rng(0))
    test_state, test_actions, test_returns = _demonstrations(np.random.default_rng(1), 256)

    def errors():
        predicted, _ = model.predict({"state": test_state}, deterministic=True)
        obs = {"state": torch.as_tensor(test_state)}
        with torch.no_grad():
            values = (model.policy.predict_values(obs) if algo == "ppo"
                      else model.critic(obs, torch.as_tensor(test_actions))[0])
        return (float(np.abs(predicted - test_actions).mean()),
                float(np.abs(values.numpy().ravel() - test_returns).mean()))

    before = errors()
    epochs = []
    warm_start(model, {"state": state}, actions, returns, epochs=30, on_epoch=lambda *done: epochs.append(done))
    after = errors()
    assert epochs == [(e, 30) for e in range(1, 31)]  # progress after each epoch
    assert after[0] < 0.1 < before[0] and after[1] < 0.1 < before[1], (before, after)
    if algo == "ppo":  # exploration is set, not cloned
        np.testing.assert_allclose(model.policy.log_std.detach().numpy(), math.log(0.1), rtol=1e-6)
    else:  # the target critics start where the critics are
        for mine, target in zip(model.critic.parameters(), model.critic_target.parameters()):
            assert torch.equal(mine, target)


def test_warm_start_leaves_out_demonstrated_actions_the_mask_forbids():
    model = _ppo(gymnasium.spaces.Discrete(5))
    rng = np.random.default_rng(0)
    state = rng.normal(size=(512, 6)).astype(np.float32)
    mask = np.ones((512, 5), np.float32)
    mask[:, 4] = 0.0
    actions = (state[:, 0] > 0).astype(np.int64)  # 0 or 1 by the sign of the first element
    actions[:64] = 4  # forbidden: without leaving them out the loss would be about 1e8
    loss = warm_start(model, {"state": state, "action_mask": mask}, actions, np.zeros(512), epochs=60)
    assert loss < 1.0
    predicted, _ = model.predict({"state": state[64:], "action_mask": mask[64:]}, deterministic=True)
    assert (predicted == actions[64:]).mean() > 0.9


def test_dagger_keeps_every_state_the_agent_drove_to_labelled_by_the_scripted_robot(user_fmu):
    """With a driver the agent drives and every step is kept, its action the scripted robot's label."""
    import dataclasses
    from pathlib import Path

    from policies.agents.common.demonstrations import demonstrations
    from policies.agents.common.inference import act
    from policies.agents.common.view import agent_env
    from policies.agents.info import AgentInfo
    from policies.agents.store import belief_file, load_model, view_of
    from policies.scripted import baseline
    from twin import scenarios

    folder = Path(__file__).resolve().parents[2] / "fixtures" / "agents" / "home-ppo"
    info = AgentInfo.load(folder)
    config = dataclasses.replace(scenarios.get("home").configure(str(folder / "config.toml")), steps=600)
    model = load_model(folder, info)
    same = dict(belief=belief_file(folder, info), kl_weight=info.kl_weight, view=view_of(info), first_episode=3)
    driven = demonstrations("home", config, 1, 0, 0.99, driver=model, **same)
    assert len(driven.actions) > 10
    # every step kept, those that drew negative feedback too: each return is the next one's discounted plus its reward
    np.testing.assert_allclose(driven.returns[:-1], driven.rewards[:-1] + 0.99 * driven.returns[1:], rtol=1e-5)
    env = agent_env("home", config, same["belief"], info.kl_weight, view_of(info))
    first, _ = env.reset(options={"run_seed": 50_003})  # run seed 50,000 + first_episode
    np.testing.assert_array_equal(driven.observations["state"][0], first["state"])
    assert driven.actions[0] == baseline("home", config).act(env.unwrapped.last_observation)
    env.close()
    rows = [{key: value[i] for key, value in driven.observations.items()} for i in range(len(driven.actions))]
    own = np.ravel(act(model, rows))
    assert (own != driven.actions).any()  # the labels are not what the driver did
    assert len(set(driven.actions.tolist())) > 1


def test_an_agent_without_intent_sees_no_intent_axes_in_the_home_state():
    """--no-intent: the semantic embedding's intent axes are gone from the state, the target slots stay."""
    import gymnasium

    from policies.agents.common.context import AgentContext, View
    from twin.policy.core import Observation
    from twin.scenarios.home import observation as o
    from twin.scenarios.home.actions import ACTIONS
    from twin.scenarios.home.config import HomeConfig
    from twin.scenarios.home.task import HomeTask

    vector = np.zeros(o.SIZE)
    vector[o.SEMANTIC.start:o.SEMANTIC.stop] = np.arange(1, 10)  # intent axes 1 2 3, target slots 4..8, social 9
    task = HomeTask(HomeConfig(), gymnasium.spaces.Discrete(len(ACTIONS)))
    seen = {}
    for intent in (True, False):
        context = AgentContext(task, view=View(intent_in_state=intent))
        context.observe(Observation(0, vector, [], []))
        seen[intent] = context.observation()["state"][o.SEMANTIC]
    assert list(seen[True]) == list(range(1, 10))
    assert list(seen[False]) == [0, 0, 0, 4, 5, 6, 7, 8, 9]


# --- soft update (section 3.5) ----------------------------------------------------------------------------

@pytest.mark.parametrize("tau", [1.0, 0.25])
def test_the_soft_update_moves_the_acting_network_tau_of_the_way_to_the_learner(tau):
    from policies.agents.ppo.ppo import IntentPPO

    model = IntentPPO(env=_Env(gymnasium.spaces.Discrete(5)), n_steps=32, batch_size=32, n_epochs=2, seed=0,
                      device="cpu", soft_update=tau)
    before = [p.detach().clone() for p in model.policy.parameters()]
    model.learn(32)
    learner, acting = list(model.learner.parameters()), list(model.policy.parameters())
    assert model.learner is not model.policy
    for old, trained, moved in zip(before, learner, acting):
        torch.testing.assert_close(moved, tau * trained + (1 - tau) * old)  # θ_act ← τ θ + (1 − τ) θ_act
    assert any(not torch.equal(old, trained) for old, trained in zip(before, learner))


def test_a_soft_update_outside_zero_to_one_is_refused():
    from policies.agents.ppo.ppo import IntentPPO

    with pytest.raises(ValueError, match=r"tau must be in \(0, 1\]"):
        IntentPPO(env=_Env(gymnasium.spaces.Discrete(5)), n_steps=32, batch_size=32, soft_update=0.0)


# --- the critic's warm-up (not the study's: for a policy cloned before it learns) -------------------------

@pytest.mark.parametrize("tau", [None, 0.1])  # with a soft update, the acting network is held as well
def test_the_critics_warmup_trains_the_value_alone_then_the_policy_learns(tau):
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

    from policies.agents.ppo.ppo import IntentPPO

    class Shared(BaseFeaturesExtractor):  # learnt features both heads read: the warm-up must hold them too
        def __init__(self, space):
            super().__init__(space, features_dim=8)
            self.linear = torch.nn.Linear(6, 8)

        def forward(self, observations):
            return torch.tanh(self.linear(observations["state"]))

    class Paid(_Env):  # a return the value can learn: the reward is the state's first number
        def step(self, action):
            obs = self.observation_space.sample()
            return obs, float(obs["state"][0]), False, False, {}

    model = IntentPPO(env=Paid(gymnasium.spaces.Discrete(5)), n_steps=32, batch_size=16, n_epochs=3, seed=0,
                      device="cpu", critic_warmup=64, soft_update=tau,
                      policy_kwargs={"features_extractor_class": Shared})
    obs = {"state": torch.randn(16, 6), "action_mask": torch.ones(16, 5)}
    probabilities = lambda: model.policy.get_distribution(obs).distribution.probs.detach().clone()  # noqa: E731
    start, value = probabilities(), [p.detach().clone() for p in model.policy.value_net.parameters()]
    held = {id(p) for p in model._action_parameters(obs, torch.zeros(16, dtype=torch.long))}
    assert id(model.policy.features_extractor.linear.weight) in held  # shared, so on the action's path
    assert not held & {id(p) for p in model.policy.value_net.parameters()}
    model.learn(64)  # two updates, at 32 and 64 decisions: both the warm-up's
    torch.testing.assert_close(probabilities(), start, rtol=0, atol=0)  # the policy bit for bit as it was
    assert any(not torch.equal(a, b) for a, b in zip(value, model.policy.value_net.parameters()))  # the value learnt
    model.learn(32, reset_num_timesteps=False)  # at 96 decisions: past the warm-up, PPO's own update
    assert not torch.equal(probabilities(), start)
    with pytest.raises(ValueError, match="warm-up is a number of decisions >= 0"):
        IntentPPO(env=_Env(gymnasium.spaces.Discrete(5)), n_steps=32, batch_size=32, critic_warmup=-1)


# --- the interaction history (section 3.1) ----------------------------------------------------------------

def test_the_history_is_the_last_states_oldest_first_zeros_before_the_first():
    from policies.agents.common.context import AgentContext, View
    from twin.policy.core import Observation
    from twin.scenarios.home import observation as o
    from twin.scenarios.home.actions import ACTIONS
    from twin.scenarios.home.config import HomeConfig
    from twin.scenarios.home.task import HomeTask

    context = AgentContext(HomeTask(HomeConfig(), gymnasium.spaces.Discrete(len(ACTIONS))), view=View(history=3))
    assert context.space["history"].shape == (3, o.SIZE)
    context.reset(0)
    for tick in range(4):
        vector = np.full(o.SIZE, float(tick + 1))
        context.observe(Observation(tick, vector, [], []))
        window = context.observation()["history"]
        if tick == 0:
            assert np.all(window[:2] == 0) and np.all(window[2] == 1.0)
    assert [row[0] for row in window] == [2.0, 3.0, 4.0]  # the last three, oldest first
    context.reset(1)
    context.observe(Observation(0, np.full(o.SIZE, 9.0), [], []))
    assert np.all(context.observation()["history"][:2] == 0)  # a new episode forgets the last one's


def test_a_history_of_decisions_holds_the_states_the_last_decisions_were_taken_in():
    """Ticks between decisions pass it by: what was heard at a decision stays in view through silence."""
    from policies.agents.common.context import AgentContext, View
    from twin.policy.core import Observation
    from twin.scenarios.home import observation as o
    from twin.scenarios.home.actions import ACTIONS
    from twin.scenarios.home.config import HomeConfig
    from twin.scenarios.home.task import HomeTask

    context = AgentContext(HomeTask(HomeConfig(), gymnasium.spaces.Discrete(len(ACTIONS))),
                           view=View(history=3, history_of="decisions"))
    context.reset(0)
    for tick in range(40):
        context.observe(Observation(tick, np.full(o.SIZE, float(tick)), [], []))
        if tick % 10 == 0:  # a decision every tenth tick
            window = context.observation()["history"]
            assert np.all(window[-1] == (tick - 10 if tick else 0.0))  # the previous decision's, not this one's
            context.acted(0)
    assert [row[0] for row in context.observation()["history"]] == [10.0, 20.0, 30.0]
    context.reset(1)
    context.observe(Observation(0, np.full(o.SIZE, 9.0), [], []))
    assert np.all(context.observation()["history"] == 0)  # a new episode forgets the last one's decisions


def test_a_history_of_anything_else_is_refused():
    from policies.agents.common.context import View
    from twin.errors import TwinError

    with pytest.raises(TwinError, match="the history is of ticks or decisions, got 'words'"):
        View(history=3, history_of="words")


def test_the_history_summary_is_the_grus_last_hidden_state():
    space = gymnasium.spaces.Dict({"state": Box(-np.inf, np.inf, (4,), np.float32),
                                   "history": Box(-np.inf, np.inf, (5, 4), np.float32)})
    features = IntentFeatures(space, history_units=3)
    assert features.features_dim == 4 + 3
    state, history = torch.randn(2, 4), torch.randn(2, 5, 4)
    out = features({"state": state, "history": history})
    torch.testing.assert_close(out[:, :4], state)
    gru, h = features.encoder, torch.zeros(2, 3)
    for t in range(5):  # the GRU recurrence by hand: r, z, n gates as torch.nn.GRU defines them
        x = history[:, t]
        gates_x = x @ gru.weight_ih_l0.T + gru.bias_ih_l0
        gates_h = h @ gru.weight_hh_l0.T + gru.bias_hh_l0
        r = torch.sigmoid(gates_x[:, :3] + gates_h[:, :3])
        z = torch.sigmoid(gates_x[:, 3:6] + gates_h[:, 3:6])
        n = torch.tanh(gates_x[:, 6:] + r * gates_h[:, 6:])
        h = (1 - z) * n + z * h
    torch.testing.assert_close(out[:, 4:], h)


# --- the action embedding, eq. (1) -------------------------------------------------------------------------

def test_the_previous_decision_is_a_one_hot_per_dimension_and_its_embedding_is_w_a_times_it():
    from policies.agents.common.context import AgentContext, View
    from twin.policy.core import Observation
    from twin.scenarios.home.config import HomeConfig
    from twin.scenarios.home.task import HomeTask

    # a home state with hallway-like decisions, MultiDiscrete([7, 5]) (sound x motion); nothing masked
    task = HomeTask(HomeConfig(), gymnasium.spaces.MultiDiscrete([7, 5]))
    context = AgentContext(task, view=View(masking=False, previous_action=True))
    context.reset(0)
    vector = np.zeros(task.state_size)
    context.observe(Observation(0, vector, [], []))
    assert np.all(context.observation()["previous_action"] == 0)  # nothing decided yet
    context.acted(np.array([3, 1]))
    expected = np.zeros(12)
    expected[[3, 7 + 1]] = 1.0
    assert np.array_equal(context.observation()["previous_action"], expected)
    space = gymnasium.spaces.Dict({"state": Box(-np.inf, np.inf, (2,), np.float32),
                                   "previous_action": Box(0, 1, (12,), np.float32)})
    features = IntentFeatures(space, action_units=4)
    one_hot = torch.as_tensor(expected, dtype=torch.float32)[None]
    out = features({"state": torch.zeros(1, 2), "previous_action": one_hot})
    torch.testing.assert_close(out[0, 2:], features.action_embedding.weight @ one_hot[0])  # ψ(a) = W_a one_hot(a)


def test_the_action_embedding_is_refused_for_continuous_actions():
    from policies.agents.common.context import AgentContext, View
    from twin.errors import TwinError
    from twin.scenarios.reaching.config import ReachingConfig
    from twin.scenarios.reaching.task import ReachingTask

    task = ReachingTask(ReachingConfig(), gymnasium.spaces.Box(-1, 1, (4,), np.float32))
    with pytest.raises(TwinError, match="the action embedding \\(eq. 1\\) is for discrete actions"):
        AgentContext(task, view=View(previous_action=True))


# --- the multi-timescale value, eqs. (10)-(13) -------------------------------------------------------------

def test_the_long_term_embedding_is_eqs_10_to_12_and_ignores_unseen_segments():
    from policies.agents.common.long_term import LongTermValue

    torch.manual_seed(0)
    value = LongTermValue(state_size=3, units=2)
    trajectories = torch.randn(2, 4, 10, 3)
    trajectories[1, :2] = 0.0  # the second sample has seen only its last two segments
    e_long, alpha = value.embedding(trajectories)
    # eq. (10) by torch's own GRU, each segment alone; h_i = [forward last; backward last]
    h = torch.stack([torch.cat(list(value.bigru(trajectories[b, i][None])[1][:, 0]), dim=0)
                     for b in range(2) for i in range(4)]).reshape(2, 4, 4)
    scores = (torch.tanh(h @ value.W_h.weight.T) @ value.w.weight.T).squeeze(-1)  # w^T tanh(W_h h_i)
    expected = torch.softmax(scores[0], dim=0)
    torch.testing.assert_close(alpha[0], expected)  # eq. (11)
    torch.testing.assert_close(alpha[1, :2], torch.zeros(2))
    torch.testing.assert_close(alpha[1, 2:], torch.softmax(scores[1, 2:], dim=0))
    torch.testing.assert_close(e_long, (alpha.unsqueeze(-1) * h).sum(1))  # eq. (12)
    nothing, weights = value.embedding(torch.zeros(1, 4, 10, 3))
    assert torch.all(nothing == 0) and torch.all(weights == 0)


def test_the_value_is_v_short_plus_w_r_e_long_plus_b_r():
    from policies.agents.common.long_term import MultiTimescalePolicy
    from policies.agents.ppo.ppo import IntentPPO

    class WithTrajectories(_Env):
        def __init__(self):
            super().__init__(gymnasium.spaces.Discrete(5))
            self.observation_space = gymnasium.spaces.Dict({**self.observation_space.spaces,
                                                            "trajectories": Box(-1, 1, (3, 10, 6), np.float32)})

    model = IntentPPO(MultiTimescalePolicy, WithTrajectories(), n_steps=32, batch_size=32, device="cpu",
                      policy_kwargs={"long_term_units": 4})
    policy = model.policy
    obs = {"state": torch.randn(5, 6), "action_mask": torch.ones(5, 5), "trajectories": torch.randn(5, 3, 10, 6)}
    features = policy.extract_features(obs, policy.vf_features_extractor)
    v_short = policy.value_net(policy.mlp_extractor.forward_critic(features))
    e_long, _ = policy.long_term.embedding(obs["trajectories"])
    expected = v_short + e_long @ policy.long_term.readout.weight.T + policy.long_term.readout.bias  # eq. (13)
    torch.testing.assert_close(policy.predict_values(obs), expected)
    values, _, _ = policy.evaluate_actions(obs, torch.zeros(5, dtype=torch.long))
    torch.testing.assert_close(values, expected)
    assert any(p is policy.long_term.readout.weight for group in policy.optimizer.param_groups
               for p in group["params"])  # it learns


def test_the_context_keeps_the_last_segments_of_ten_states():
    from policies.agents.common.context import AgentContext, View
    from twin.policy.core import Observation
    from twin.scenarios.home import observation as o
    from twin.scenarios.home.actions import ACTIONS
    from twin.scenarios.home.config import HomeConfig
    from twin.scenarios.home.task import HomeTask

    context = AgentContext(HomeTask(HomeConfig(), gymnasium.spaces.Discrete(len(ACTIONS))), view=View(long_term=2))
    context.reset(0)
    for tick in range(35):  # three whole segments and five states of a fourth
        context.observe(Observation(tick, np.full(o.SIZE, float(tick)), [], []))
    trajectories = context.observation()["trajectories"]
    assert trajectories.shape == (2, 10, o.SIZE)
    assert [row[0] for row in trajectories[0]] == list(range(10, 20))
    assert [row[0] for row in trajectories[1]] == list(range(20, 30))


# --- the counterexample automaton, section 3.4 ---------------------------------------------------------------

def _samples(automaton, centre, actions, fails, rng, n=10):
    from policies.agents.common.automaton import Sample

    for action, fail in zip(actions, fails):
        for _ in range(n):
            state = centre + 0.01 * rng.standard_normal(len(centre))
            automaton.record(Sample(state, action, state, fail, 1.0))


def test_table_1s_triggers_make_a_counterexample():
    from policies.agents.common.automaton import CounterexampleAutomaton

    a = CounterexampleAutomaton(4)
    assert a.is_failure(0.0, True, 0.0, 1)  # an explicit interruption
    assert a.is_failure(0.3, False, 1.0, 1)  # an emotional fluctuation beyond 0.2
    assert not a.is_failure(0.1, False, 0.0, 4)
    assert a.is_failure(0.0, False, 0.0, 5)  # stagnation: five of the same with nothing gained
    assert not a.is_failure(0.0, False, 1.0, 5)


def test_a_decision_is_judged_on_the_fall_of_the_smoothed_positivity_and_continue_repeats_nothing():
    """AgentView._counterexample on hand-made decisions at home: f_emo falling 0.3 over a decision is a
    fluctuation, 0.1 is not (whatever the raw channels did between ticks); five `continue`s in a row after
    one wait are no stagnation, five waits are."""
    from types import SimpleNamespace

    from policies.agents.common.automaton import CounterexampleAutomaton
    from policies.agents.common.view import AgentView
    from twin.scenarios.home import observation as o
    from twin.scenarios.home.actions import CONTINUE, index
    from twin.scenarios.home.config import HomeConfig
    from twin.scenarios.home.task import HomeTask

    automaton = CounterexampleAutomaton(CONTINUE + 1)
    task = HomeTask(HomeConfig(), gymnasium.spaces.Discrete(CONTINUE + 1))
    view = SimpleNamespace(task=task, _repeats=0, _last_action=None,
                           context=SimpleNamespace(worst_deviation=np.array([0.9, 0.9, 0.0]), vector=None,
                                                   state=lambda: np.ones(o.SIZE), task=task))
    after = np.zeros(o.SIZE)
    after[o.SPEECH_MISSING] = after[o.FACE_MISSING] = after[o.SEMANTIC_MISSING] = 0.0  # all modalities: kept

    def decide(action, emotion_before, emotion_after):
        after[o.EMOTION] = emotion_after
        view.context.vector = after
        AgentView._counterexample(view, automaton, np.ones(o.SIZE), emotion_before, action, 0.0)
        return automaton.samples[-1].failure

    assert decide(index("wait"), 0.8, 0.5)  # a fall of 0.3
    assert not decide(CONTINUE, 0.6, 0.5)  # 0.1: not a fluctuation, though the raw channels fell 0.9
    assert not any(decide(CONTINUE, 0.5, 0.5) for _ in range(5)) and view._repeats == 1
    assert [decide(index("wait"), 0.5, 0.5) for _ in range(4)] == [False, False, False, True]


def test_home_interruption_is_idle_feedback_or_a_load_jump_not_the_drift_of_a_pending_request():
    from twin.scenarios.home import observation as o
    from twin.scenarios.home.actions import ACTIONS
    from twin.scenarios.home.config import HomeConfig
    from twin.scenarios.home.task import LOAD_JUMP, HomeTask

    task, before = HomeTask(HomeConfig(), gymnasium.spaces.Discrete(len(ACTIONS))), np.zeros(o.SIZE)

    def interrupted(present, idle, load):
        v = np.zeros(o.SIZE)
        v[o.FEEDBACK] = [present, 0.0, load, idle]
        return task.deviation(v, before)[2]

    assert interrupted(1.0, 1.0, 0.0) == 1.0  # the person idle on their request
    assert interrupted(1.0, 0.0, LOAD_JUMP) == 1.0  # e.g. spoken to while busy
    assert interrupted(1.0, 0.0, 0.04) == 0.0  # two seconds of a pending request
    assert interrupted(0.0, 1.0, 0.3) == 0.0  # no feedback this tick


def test_the_automaton_masks_the_failing_transition_of_a_faulty_state_and_shapes_its_reward():
    from policies.agents.common.automaton import CounterexampleAutomaton, Sample

    rng = np.random.default_rng(0)
    a = CounterexampleAutomaton(4, states=4, min_support=5)
    here, there = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    _samples(a, here, [0, 1], [True, False], rng)  # here, action 0 always fails
    _samples(a, there, [2, 3], [False, False], rng)
    a.record(Sample(here, 3, here, True, 0.3))  # too little of the person seen: removed
    assert len(a.samples) == 40
    a.rebuild()
    assert len(a.centres) == 2  # k-means' four centres on two clusters merge into two states
    assert list(a.mask(here)) == [0.0, 1.0, 1.0, 1.0] and list(a.mask(there)) == [1.0] * 4
    assert a.shaping(here, 0) == pytest.approx(-1.0) and a.shaping(here, 1) == 0.0
    assert a.failure_rate(here)[3] == 0.0  # never tried here: unknown, not failing


def test_a_state_acting_like_the_window_is_not_a_fault_and_sparse_cells_are_not_judged():
    from policies.agents.common.automaton import CounterexampleAutomaton

    rng = np.random.default_rng(1)
    alike = CounterexampleAutomaton(2, states=1, min_support=5)
    _samples(alike, np.array([1.0, 0.0]), [0, 1], [True, False], rng)  # one state: its actions are the mean's
    alike.rebuild()
    assert list(alike.mask(np.array([1.0, 0.0]))) == [1.0, 1.0]  # KL 0 < 0.02: not an actual fault
    sparse = CounterexampleAutomaton(4, states=2, min_support=5)
    _samples(sparse, np.array([1.0, 0.0]), [0, 1], [True, False], rng, n=4)
    _samples(sparse, np.array([0.0, 1.0]), [2], [False], rng, n=8)
    sparse.rebuild()
    assert list(sparse.mask(np.array([1.0, 0.0]))) == [1.0] * 4  # 4 observations of a cell: too few


def test_the_merge_criterion_is_the_studys_three_conditions():
    from policies.agents.common.automaton import CounterexampleAutomaton

    a = CounterexampleAutomaton(3, epsilon=0.05, rho=0.2, eta=0.5, min_support=5)
    s, p = np.array([1.0, 0.0]), np.array([0.5, 0.5])
    assert a.mergeable(s, s * 2, p, p, {0, 1}, {0, 1}, 3, 3)
    assert not a.mergeable(s, np.array([0.7, 0.7]), p, p, {0, 1}, {0, 1}, 3, 3)  # cosine distance 0.29
    assert not a.mergeable(s, s, p, np.array([0.9, 0.1]), {0, 1}, {0, 1}, 3, 3)  # TV 0.4
    assert not a.mergeable(s, s, p, p, {0, 1}, {1, 2}, 3, 3)  # Jaccard 1/3
    assert not a.mergeable(s, s, p, p, {0, 1}, {0, 1}, 2, 2)  # support 4 < 5


def test_a_saved_automaton_masks_the_same_and_stays_frozen(tmp_path):
    from policies.agents.common.automaton import CounterexampleAutomaton

    rng = np.random.default_rng(2)
    a = CounterexampleAutomaton(4, states=4)
    _samples(a, np.array([1.0, 0.0, 0.0]), [0, 1], [True, False], rng)
    _samples(a, np.array([0.0, 1.0, 0.0]), [2, 3], [False, False], rng)
    a.rebuild()
    a.save(tmp_path / "automaton.json")
    b = CounterexampleAutomaton.load(tmp_path / "automaton.json")
    for state in (np.array([1.0, 0.02, 0.0]), np.array([0.0, 1.0, 0.01])):
        assert list(b.mask(state)) == list(a.mask(state))
    before = b.centres.copy()
    b.rebuild()
    assert b.frozen and np.array_equal(b.centres, before)
    # one saved before its first build (a run stopped in its first steps) loads, with no states and no mask
    CounterexampleAutomaton(4).save(tmp_path / "empty.json")
    empty = CounterexampleAutomaton.load(tmp_path / "empty.json")
    assert empty.centres.shape == (0, 0) and list(empty.mask(np.ones(3))) == [1.0] * 4
    # emptied: the built one's settings, none of its states (what docs/results/home/ play clones with)
    fresh = CounterexampleAutomaton.emptied(tmp_path / "automaton.json")
    assert (fresh.n_actions, fresh.k, fresh.seed) == (4, 4, a.seed) and fresh.rebuilds == 0
    assert all(list(fresh.mask(state)) == [1.0] * 4 for state in (np.array([1.0, 0.02, 0.0]), np.ones(3)))


def test_the_automaton_forbids_only_what_fails_more_than_the_rest_does_there():
    from policies.agents.common.automaton import CounterexampleAutomaton

    rng = np.random.default_rng(3)
    a = CounterexampleAutomaton(4, states=2)
    here = np.array([1.0, 0.0, 0.0])
    _samples(a, here, [0, 1], [True, True], rng)  # everything fails here alike (a learner's first steps)
    _samples(a, np.array([0.0, 1.0, 0.0]), [2, 3], [False, False], rng)
    a.rebuild()
    assert a.faulty[a.state_of(here)] and list(a.mask(here)) == [1.0] * 4
    assert a.shaping(here, 0) == pytest.approx(-1.0)  # but the reward still learns that it fails
