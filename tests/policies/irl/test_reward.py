"""The fitted reward `twin irl --out` saves for learners (policies.irl.reward)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from policies.irl import reward
from policies.irl.dataset import FEATURES
from tests.helpers import run_twin
from twin.errors import TwinError
from twin.scenarios.hallway import observation


def hand_made(seed: int = 0) -> reward.LinearReward:
    columns = len(reward.features_of(np.zeros(observation.SIZE), tuple(FEATURES)))
    rng = np.random.default_rng(seed)
    return reward.LinearReward(rng.normal(size=(columns + 1, 7)), rng.normal(size=columns),
                               rng.uniform(0.5, 2.0, size=columns), tuple(FEATURES))


def test_the_features_of_an_observation_are_the_datasets_columns_in_their_order():
    vector = np.arange(observation.SIZE, dtype=np.float32)
    x = reward.features_of(vector, tuple(FEATURES))
    # keypoints (500), blocked_path, speaking, odometry (5): FEATURES' order, obstacle_ahead left out
    assert len(x) == 507
    assert np.array_equal(x[:500], vector[:500])
    assert x[500] == vector[observation.BLOCKED] and x[501] == vector[observation.SPEAKING]
    assert np.array_equal(x[502:], vector[observation.ODOMETRY])


def test_a_saved_reward_loads_and_gives_the_same_rewards(tmp_path):
    model = hand_made()
    model.save(tmp_path)
    loaded = reward.load(tmp_path)
    X = np.random.default_rng(1).normal(size=(3, len(model.mean)))
    expected = np.hstack([(X - model.mean) / model.sd, np.ones((3, 1))]) @ model.theta
    assert np.allclose(loaded.rewards(X), expected)


def test_a_missing_or_foreign_reward_is_refused_with_its_reason(tmp_path):
    with pytest.raises(TwinError, match="no reward folder"):
        reward.load(tmp_path / "nothing")
    with pytest.raises(TwinError, match="holds no fitted reward"):
        reward.load(tmp_path)
    hand_made().save(tmp_path)
    meta = json.loads((tmp_path / reward.REWARD_JSON).read_text())
    (tmp_path / reward.REWARD_JSON).write_text(json.dumps({**meta, "scenario": "home"}))
    with pytest.raises(TwinError, match="reward of the 'home' scenario"):
        reward.load(tmp_path)
    (tmp_path / reward.REWARD_JSON).write_text(json.dumps({**meta, "features": ["keypoints"]}))
    with pytest.raises(TwinError, match="feature columns"):
        reward.load(tmp_path)


@pytest.mark.slow
def test_twin_irl_linear_saves_a_loadable_reward(small_dataset, tmp_path):
    run_twin("irl", "hallway", small_dataset, "--reward", "linear", "--folds", "2", "--epochs", "5",
             "--out", str(tmp_path), check=True)
    loaded = reward.load(tmp_path)
    assert loaded.theta.shape == (508, 7) and loaded.features == tuple(FEATURES)
