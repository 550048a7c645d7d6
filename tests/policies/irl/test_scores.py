"""Accuracy and macro-averaged precision (the study's section 4.3) by hand."""

import numpy as np
import pytest

from policies.irl import scores


def test_precision_per_class_and_its_macro_average():
    truth = np.array([0, 0, 0, 1, 1, 2])
    predicted = np.array([0, 0, 1, 1, 0, 0])
    # class 0: predicted 4 times, right twice; class 1: 2 times, right once; class 2 never predicted -> 0
    assert scores.precisions(truth, predicted, 3).tolist() == [0.5, 0.5, 0.0]
    assert scores.macro_precision(truth, predicted, 3) == pytest.approx(1 / 3)
    assert scores.accuracy(truth, predicted) == pytest.approx(3 / 6)
    assert scores.recalls(truth, predicted, 3).tolist() == pytest.approx([2 / 3, 0.5, 0.0])


def test_interval_across_folds():
    summary = scores.across_folds([0.8, 0.9, 0.7, 0.8, 0.8])
    assert summary["mean"] == pytest.approx(0.8)
    half = 2.776445 * np.std([0.8, 0.9, 0.7, 0.8, 0.8], ddof=1) / np.sqrt(5)  # t(0.975, 4)
    assert summary["high"] - summary["mean"] == pytest.approx(half, rel=1e-5)
