"""The study's ANN reward: its layers and the MaxEnt objective."""

import math

import pytest
import torch

from policies.irl.ann import AnnReward, RewardNet, maxent_nll


def test_the_studys_layer_sizes():
    net = RewardNet(507, 7)
    sizes = [(m.in_features, m.out_features) for m in net.net if isinstance(m, torch.nn.Linear)]
    assert sizes == [(507, 64), (64, 28), (28, 64), (64, 128), (128, 64), (64, 7)]


def test_objective_is_the_expert_reward_against_the_log_partition():
    rewards = torch.tensor([[1.0, 0.0], [0.0, 2.0]])
    value = maxent_nll(rewards, torch.tensor([0, 1]))
    expected = -((1 - math.log(math.e + 1)) + (2 - math.log(1 + math.e ** 2))) / 2
    assert float(value) == pytest.approx(expected)


def test_training_lowers_the_objective():
    torch.manual_seed(0)
    X = torch.randn(400, 5)
    y = (X[:, 0] > 0).long()
    model = AnnReward(5, 2, seed=0, lr=1e-2, batch=64)
    pool = torch.arange(400).numpy()
    first = model.epoch(X, y, pool, 400)
    for _ in range(5):
        last = model.epoch(X, y, pool, 400)
    assert last < first and (model.rewards(X).argmax(1) == y.numpy()).mean() > 0.9
