"""MaxEnt IRL with a linear reward (the hallway study, section 4.2.2), fitted by L-BFGS-B.

The reward of action (sound) j in state s is linear in the state's features: R(s, j) = X_s . theta_j,
theta in R^{n x z}. The demonstrator is modelled as choosing by a softmax of the rewards, eq. (1):

    P(a_i | s_i; theta) = exp(X_i . theta_{a_i}) / sum_j exp(X_i . theta_j)

and theta minimises the negative log-likelihood of the demonstrations,

    L(theta) = - sum_i w_i log P(a_i | s_i; theta)  (+ l2/2 |theta|^2),

whose gradient is X^T (W (P - Y)) + l2 theta, Y the one-hot labels. The weights w_i are the copies of
each row in a randomly oversampled training set (folds.copies), so the weighted sum is the study's sum over
the oversampled rows. We divide by sum_i w_i (the mean; the same minimiser, a tolerance that does not grow
with the data) and add a small ridge term l2, which the study does not have: without it, classes that
the features separate drive theta to infinity and L-BFGS-B never converges.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy import optimize
from scipy.special import log_softmax


def with_bias(X: np.ndarray) -> np.ndarray:
    """X with a column of ones appended (each sound's reward gets a constant term)."""
    return np.hstack([X, np.ones((len(X), 1), dtype=X.dtype)])


def nll_and_gradient(theta: np.ndarray, X: np.ndarray, y: np.ndarray, classes: int,
                     weights: np.ndarray | None = None, l2: float = 0.0) -> tuple[float, np.ndarray]:
    """L(theta) / sum(w) and its gradient, for scipy's minimize(jac=True).

    theta: (n * classes,) the flattened n x classes parameter matrix; X: (m, n) features; y: (m,) action
    indices; weights: (m,) copies of each row (ones by default); l2: ridge coefficient.
    """
    theta = theta.reshape(X.shape[1], classes)
    w = np.ones(len(X)) if weights is None else np.asarray(weights, dtype=np.float64)
    total = w.sum()
    log_p = log_softmax(X @ theta, axis=1)  # log P(a | s_i; theta) for every a, eq. (1)
    value = -np.dot(w, log_p[np.arange(len(X)), y]) / total
    residual = np.exp(log_p)
    residual[np.arange(len(X)), y] -= 1.0  # P - Y
    gradient = X.T @ (residual * (w / total)[:, None])
    value += 0.5 * l2 * float(np.sum(theta * theta))
    gradient += l2 * theta
    return float(value), gradient.ravel()


def rewards(theta: np.ndarray, X: np.ndarray) -> np.ndarray:
    """R(s, a) = X_s . theta_a for every row of X (features with the bias column) and every action."""
    return X @ theta


def fit(X: np.ndarray, y: np.ndarray, classes: int, weights: np.ndarray | None = None, l2: float = 1e-4,
        iterations: int = 100, each_iteration: Callable[[int, np.ndarray], None] | None = None) -> np.ndarray:
    """theta* = argmin L(theta) by L-BFGS-B, from theta = 0; returns the (n, classes) matrix.

    X: (m, n) features, bias column included; y: (m,) actions; weights: oversampling copies;
    iterations: L-BFGS-B's iteration limit (the study's 'epochs' of this model); each_iteration(t, theta):
    called after every iteration, for the per-epoch curves.
    """
    X = np.asarray(X, dtype=np.float64)
    y = np.asarray(y, dtype=np.int64)
    shape = (X.shape[1], classes)
    count = [0]

    def callback(intermediate):
        theta = intermediate.x if hasattr(intermediate, "x") else intermediate
        if each_iteration is not None:
            each_iteration(count[0], theta.reshape(shape))
        count[0] += 1

    result = optimize.minimize(nll_and_gradient, np.zeros(shape[0] * shape[1]), args=(X, y, classes, weights, l2),
                               jac=True, method="L-BFGS-B", callback=callback,
                               options={"maxiter": iterations, "maxcor": 20})
    return result.x.reshape(shape)
