"""twin/Reaching-v0: a Gymnasium env over the same co-simulation."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import twin.scenarios.envs  # noqa: F401


@pytest.fixture
def env(user_fmu):
    env = gymnasium.make("twin/Reaching-v0", steps=120)
    yield env
    env.close()


def test_passes_the_env_checker(env):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*Box observation space (minimum|maximum) value is")
        check_env(env.unwrapped)


def test_spaces(env):
    assert env.observation_space.shape == (33,)
    assert env.action_space.shape == (4,)
    assert (env.action_space.low == -1).all() and (env.action_space.high == 1).all()


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    trace = [obs]
    for action in actions:
        obs, reward, terminated, truncated, info = env.step(action)
        trace.append(np.append(obs, reward))
    return np.concatenate(trace), truncated, info


def test_same_seed_same_rollout(env):
    actions = np.random.default_rng(0).uniform(-1, 1, (120, 4)).astype(np.float32)
    a, truncated, info = rollout(env, 5, actions)
    b, _, _ = rollout(env, 5, actions)
    assert np.array_equal(a, b)
    assert truncated and info["tick"] == 120


def test_observation_reports_the_target(env):
    env.reset(seed=1)
    seen = []
    for _ in range(60):
        obs, *_ = env.step(np.zeros(4, dtype=np.float32))
        seen.append((obs[32], np.linalg.norm(obs[29:32])))
    assert seen[0] == (0.0, 0.0)  # the episode opens with an inter-stimulus interval
    present = [norm for flag, norm in seen if flag == 1.0]
    assert present and all(norm == pytest.approx(0.04 * 9 * np.sqrt(3), rel=1e-6) for norm in present)


def test_zero_torque_lets_the_arm_fall_and_costs_motion(env):
    env.reset(seed=2)
    rewards = [env.step(np.zeros(4, dtype=np.float32))[1] for _ in range(30)]
    assert sum(rewards) < 0  # the falling hand pays the motion penalty, touching nothing
