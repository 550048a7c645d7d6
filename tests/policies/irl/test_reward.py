"""The fitted reward `twin irl --out` saves for learners (policies.irl.reward)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from policies.irl import reward
from policies.irl.dataset import DEFAULT_HISTORY, FEATURES, HISTORY, history_of
from tests.helpers import run_twin
from twin.errors import TwinError
from twin.scenarios.hallway import observation


def hand_made(seed: int = 0, history=False) -> reward.LinearReward:
    columns = len(reward.features_of(np.zeros(observation.SIZE), tuple(FEATURES))) + len(history_of(history))
    rng = np.random.default_rng(seed)
    return reward.LinearReward(theta=rng.normal(size=(columns + 1, 7)), mean=rng.normal(size=columns),
                               sd=rng.uniform(0.5, 2.0, size=columns), features=tuple(FEATURES), history=history)


def test_the_features_of_an_observation_are_the_datasets_columns_in_their_order():
    vector = np.arange(observation.SIZE, dtype=np.float32)
    x = reward.features_of(vector, tuple(FEATURES))
    # keypoints (500), blocked_path, speaking, odometry (5): FEATURES' order, obstacle_ahead left out
    assert len(x) == 507
    assert np.array_equal(x[:500], vector[:500])
    assert x[500] == vector[observation.BLOCKED] and x[501] == vector[observation.SPEAKING]
    assert np.array_equal(x[502:], vector[observation.ODOMETRY])


@pytest.mark.parametrize("history", [False, True, tuple(HISTORY)])
def test_a_saved_reward_loads_and_gives_the_same_rewards(tmp_path, history):
    model = hand_made(history=history)
    model.save(tmp_path)
    loaded = reward.load(tmp_path)
    assert loaded.history == history_of(history) and len(loaded.mean) == 507 + len(history_of(history))
    X = np.random.default_rng(1).normal(size=(3, len(model.mean)))
    expected = np.hstack([(X - model.mean) / model.sd, np.ones((3, 1))]) @ model.theta
    assert np.allclose(loaded.rewards(X), expected)


def test_a_reward_saved_with_history_true_reads_the_two_history_features(tmp_path):
    hand_made(history=True).save(tmp_path)  # reward.json's "history" was true or false before it was a list
    meta = json.loads((tmp_path / reward.REWARD_JSON).read_text())
    (tmp_path / reward.REWARD_JSON).write_text(json.dumps({**meta, "history": True}))
    assert reward.load(tmp_path).history == DEFAULT_HISTORY
    (tmp_path / reward.REWARD_JSON).write_text(json.dumps({**meta, "history": ["since_moved"]}))
    with pytest.raises(TwinError, match="unknown history feature.*since_moved"):
        reward.load(tmp_path)


def test_a_saved_ann_reward_is_the_studys_network_and_gives_the_same_rewards(tmp_path):
    import torch

    from policies.irl.ann import LAYERS, RewardNet

    torch.manual_seed(0)
    columns = 509
    rng = np.random.default_rng(2)
    model = reward.NetworkReward(net=RewardNet(columns, 7), mean=rng.normal(size=columns),
                                 sd=rng.uniform(0.5, 2.0, size=columns), features=tuple(FEATURES), history=True)
    model.save(tmp_path)
    meta = json.loads((tmp_path / reward.REWARD_JSON).read_text())
    assert meta["learner"] == "ann" and meta["layers"] == list(LAYERS) and meta["columns"] == columns
    loaded = reward.load(tmp_path)
    assert isinstance(loaded, reward.NetworkReward) and loaded.history
    X = rng.normal(size=(4, columns))
    with torch.no_grad():
        expected = model.net(torch.from_numpy(((X - model.mean) / model.sd).astype(np.float32))).numpy()
    assert loaded.rewards(X).shape == (4, 7) and np.allclose(loaded.rewards(X), expected, atol=1e-6)
    (tmp_path / reward.REWARD_JSON).write_text(json.dumps({**meta, "layers": [64, 28]}))
    with pytest.raises(TwinError, match="its ann reward's weights do not fit its 509 columns"):
        reward.load(tmp_path)


def test_the_ann_reward_fitted_on_a_recording_explains_its_sounds_and_is_seeded(small_dataset):
    from policies.irl import dataset

    demos = dataset.load(small_dataset, with_history=True)
    fitted = reward.fit_whole(demos, "ann", epochs=20, seed=0, oversampled=False)
    assert isinstance(fitted, reward.NetworkReward) and fitted.history and len(fitted.mean) == 509
    again = reward.fit_whole(demos, "ann", epochs=20, seed=0, oversampled=False)
    R = fitted.rewards(demos.X)
    assert R.tobytes() == again.rewards(demos.X).tobytes()  # the seed fixes the fit
    # the study's objective (the demonstrated sounds' negative log-likelihood): below half of chance's log 7
    nll = -(R[np.arange(len(R)), demos.y] - np.log(np.exp(R).sum(axis=1))).mean()
    assert nll < 0.5 * np.log(7)
    with pytest.raises(TwinError, match="one of linear, ann, got 'bc'"):
        reward.fit_whole(demos, "bc")


def test_the_log_policy_is_the_reward_less_its_level_in_each_state():
    model = hand_made(4)
    X = np.random.default_rng(5).normal(size=(6, len(model.mean))) * 50  # large rewards: no overflow
    R, log_pi = model.rewards(X), model.log_policy(X)
    assert np.allclose(np.exp(log_pi).sum(axis=1), 1.0) and (log_pi <= 0).all()
    assert np.allclose(R - log_pi, (R - log_pi)[:, :1])  # one constant a state: the same choices
    level = np.random.default_rng(6).normal(size=(len(model.theta), 1))  # c(s), the same for every sound
    shifted = reward.LinearReward(theta=model.theta + level, mean=model.mean, sd=model.sd, features=model.features)
    assert not np.allclose(shifted.rewards(X), R) and np.allclose(shifted.log_policy(X), log_pi)


def test_the_advantage_scores_the_rewards_own_choice_zero_in_every_state():
    model = hand_made(4)
    X = np.random.default_rng(7).normal(size=(6, len(model.mean))) * 50
    R, A = model.rewards(X), model.advantage(X)
    assert np.allclose(A.max(axis=1), 0.0) and (A <= 0).all()
    assert (A.argmax(axis=1) == R.argmax(axis=1)).all() and np.allclose(R - A, (R - A)[:, :1])
    assert np.allclose(A, model.log_policy(X) - model.log_policy(X).max(axis=1, keepdims=True))


def test_a_reward_with_history_reads_the_episodes_past_step_by_step():
    model = hand_made(history=True)
    past = model.past(0.1)
    vector = np.zeros(observation.SIZE, dtype=np.float32)
    with pytest.raises(TwinError, match="give features_of the episode's History"):
        model.features_of(vector)
    rows = []
    for blocked in (0, 1, 1, 1):
        vector[observation.BLOCKED] = blocked
        rows.append(model.features_of(vector, past))
    # the study's 507 columns, then since_blocked and since_speaking in s (10 s: never)
    assert all(len(r) == 509 for r in rows) and rows[3][500] == 1.0
    assert [r[507] for r in rows] == pytest.approx([10.0, 0.0, 0.1, 0.2]) and {r[508] for r in rows} == {10.0}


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
    (tmp_path / reward.REWARD_JSON).write_text(json.dumps({**meta, "history": True}))
    with pytest.raises(TwinError, match="has 507 feature columns, the hallway env gives 509 for .*since_speaking"):
        reward.load(tmp_path)  # 509 columns with the history: not this reward's 507
    (tmp_path / reward.REWARD_JSON).write_text(json.dumps({**meta, "history": "yes"}))
    with pytest.raises(TwinError, match="'history' must be true, false or a list of history features"):
        reward.load(tmp_path)


@pytest.mark.slow
def test_twin_irl_linear_saves_a_loadable_reward(small_dataset, tmp_path):
    run_twin("irl", "hallway", small_dataset, "--reward", "linear", "--folds", "2", "--epochs", "5",
             "--out", str(tmp_path), check=True)
    loaded = reward.load(tmp_path)
    assert loaded.theta.shape == (508, 7) and loaded.features == tuple(FEATURES) and not loaded.history
    run_twin("irl", "hallway", small_dataset, "--reward", "linear", "--folds", "2", "--epochs", "5", "--history",
             "--out", str(tmp_path / "history"), check=True)
    assert reward.load(tmp_path / "history").theta.shape == (510, 7)  # and the two history columns
    run_twin("irl", "hallway", small_dataset, "--reward", "linear", "--folds", "2", "--epochs", "5", "--history",
             "since_stopped", "--out", str(tmp_path / "stopped"), check=True)
    stopped = reward.load(tmp_path / "stopped")
    assert stopped.theta.shape == (509, 7) and stopped.history == ("since_stopped",)
