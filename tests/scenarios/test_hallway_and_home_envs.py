"""twin/Hallway-v0 and twin/HomeAssistant-v0 over the same co-simulation."""

import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import twin.scenarios.envs  # noqa: F401

SHORT = {"twin/Hallway-v0": {"steps": 80}, "twin/HomeAssistant-v0": {"steps": 200}}


@pytest.fixture(params=list(SHORT))
def env(request, user_fmu):
    env = gymnasium.make(request.param, **SHORT[request.param])
    yield env
    env.close()


def test_passes_the_env_checker(env):
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*Box observation space (minimum|maximum) value is")
        check_env(env.unwrapped)


def flatten(observation):
    if isinstance(observation, dict):
        return np.concatenate([np.ravel(v) for _, v in sorted(observation.items())])
    return np.ravel(observation)


def rollout(env, seed):
    env.action_space.seed(seed)
    observation, _ = env.reset(seed=seed)
    trace, done = [flatten(observation)], False
    while not done:
        observation, reward, terminated, truncated, info = env.step(env.action_space.sample())
        trace.append(np.append(flatten(observation), reward))
        done = terminated or truncated
    return trace, info


def test_same_seed_same_rollout(env):
    a, info = rollout(env, 4)
    b, _ = rollout(env, 4)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
    assert info["tick"] == env.unwrapped.config.steps


def test_home_steps_last_as_long_as_their_action(user_fmu):
    env = gymnasium.make("twin/HomeAssistant-v0", steps=400)
    env.reset(seed=0)
    ticks = []
    for action in (0, 11, 11):  # wait (1 s), then drive to the living room, already there the second time
        _, _, _, _, info = env.step(action)
        ticks.append(info["tick"])
    env.close()
    assert ticks[0] == 10 and ticks[1] > ticks[0] and ticks[2] - ticks[1] <= 2


def test_the_truth_is_not_in_the_observation(user_fmu):
    env = gymnasium.make("twin/HomeAssistant-v0", steps=200)
    observation, info = env.reset(seed=1)
    assert "intent" in info and observation.shape == (52,)
    env.close()
