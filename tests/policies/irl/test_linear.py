"""The linear MaxEnt IRL objective (study eq. (1) and its NLL) against hand computation, and its fit."""

import numpy as np
import pytest
from scipy import optimize

from policies.irl import folds, linear


def test_nll_and_gradient_match_a_hand_computation():
    # 2 samples, 2 features, 2 actions; theta = [[1, 0], [0, 1]] gives sample 0 the scores (1, 0), sample 1 (0, 2)
    X = np.array([[1.0, 0.0], [0.0, 2.0]])
    y = np.array([0, 0])
    theta = np.array([[1.0, 0.0], [0.0, 1.0]])
    value, gradient = linear.nll_and_gradient(theta.ravel(), X, y, 2)
    p0 = np.exp(1) / (np.exp(1) + 1)  # P(a=0 | s_0)
    p1 = 1 / (1 + np.exp(2))          # P(a=0 | s_1)
    assert value == pytest.approx(-(np.log(p0) + np.log(p1)) / 2)
    # dL/dtheta = X^T (P - Y) / m
    residual = np.array([[p0 - 1, 1 - p0], [p1 - 1, 1 - p1]])
    assert gradient.reshape(2, 2) == pytest.approx(X.T @ residual / 2)


def test_gradient_matches_finite_differences_with_weights_and_ridge():
    rng = np.random.default_rng(1)
    X, y = rng.normal(size=(12, 4)), rng.integers(0, 3, 12)
    weights = rng.integers(1, 4, 12).astype(float)
    theta = rng.normal(size=12)
    error = optimize.check_grad(lambda t: linear.nll_and_gradient(t, X, y, 3, weights, 0.1)[0],
                                lambda t: linear.nll_and_gradient(t, X, y, 3, weights, 0.1)[1], theta)
    assert error < 1e-5


def test_weights_of_an_oversampled_set_give_its_nll():
    rng = np.random.default_rng(2)
    X, y = rng.normal(size=(20, 3)), np.array([0] * 16 + [1] * 3 + [2])
    index = folds.oversample(y, seed=0)
    theta = rng.normal(size=9)
    weighted = linear.nll_and_gradient(theta, X, y, 3, folds.copies(index, len(y)))
    materialised = linear.nll_and_gradient(theta, X[index], y[index], 3)
    assert weighted[0] == pytest.approx(materialised[0])
    assert weighted[1] == pytest.approx(materialised[1])


def test_fit_recovers_the_demonstrator_and_reports_each_iteration():
    rng = np.random.default_rng(3)
    X = rng.normal(size=(300, 2))
    y = np.where(X[:, 1] > 1, 2, (X[:, 0] > 0).astype(int))  # three actions told apart by the features
    iterations = []
    theta = linear.fit(linear.with_bias(X), y, 3, iterations=50, each_iteration=lambda t, th: iterations.append(t))
    assert theta.shape == (3, 3)
    predicted = np.argmax(linear.rewards(theta, linear.with_bias(X)), axis=1)
    assert np.mean(predicted == y) > 0.9
    assert iterations == list(range(len(iterations))) and 1 < len(iterations) <= 50
