"""Accuracy and macro-averaged precision per fold, and their mean with an interval across folds
(the hallway study, section 4.3: epsilon_k, delta_{j,k}, delta-hat_k, delta-bar)."""

from __future__ import annotations

import numpy as np


def accuracy(truth: np.ndarray, predicted: np.ndarray) -> float:
    """epsilon_k: the share of samples whose predicted class (argmax of the rewards) is the true one."""
    return float(np.mean(np.asarray(truth) == np.asarray(predicted)))


def precisions(truth: np.ndarray, predicted: np.ndarray, classes: int) -> np.ndarray:
    """delta_{j,k} for j = 0..classes-1: of the samples predicted j, the share that are j.

    A class never predicted has no precision in the study's equation (0/0); it counts as 0 here (as
    scikit-learn's zero_division default does), so a model that never plays a sound is not rewarded.
    """
    truth, predicted = np.asarray(truth), np.asarray(predicted)
    out = np.zeros(classes)
    for j in range(classes):
        chosen = predicted == j
        if chosen.any():
            out[j] = np.mean(truth[chosen] == j)
    return out


def recalls(truth: np.ndarray, predicted: np.ndarray, classes: int) -> np.ndarray:
    """Of the samples of class j, the share predicted j (0 for a class absent from `truth`): the precisions
    with truth and prediction swapped."""
    return precisions(predicted, truth, classes)


def macro_precision(truth: np.ndarray, predicted: np.ndarray, classes: int) -> float:
    """delta-hat_k = (1/C) sum_j delta_{j,k}."""
    return float(precisions(truth, predicted, classes).mean())


def across_folds(values) -> dict:
    """The mean over folds (epsilon-bar, delta-bar) with a 95 % t interval over the K fold values."""
    values = np.asarray(values, dtype=np.float64)
    mean = float(values.mean())
    if len(values) < 2:
        return {"mean": mean, "low": mean, "high": mean, "folds": values.tolist()}
    from scipy import stats  # here, not at the top: scipy.stats costs a second, and a plan check needs none

    half = float(stats.t.ppf(0.975, len(values) - 1) * values.std(ddof=1) / np.sqrt(len(values)))
    return {"mean": mean, "low": mean - half, "high": mean + half, "folds": values.tolist()}
