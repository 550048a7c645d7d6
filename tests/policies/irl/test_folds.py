"""Cross-validation splits and random oversampling."""

import numpy as np
import pytest

from policies.irl import folds


def test_stratified_folds_validate_every_row_once_with_each_class_in_every_fold():
    y = np.array([0] * 90 + [1] * 10 + [2] * 5)
    splits = folds.kfold(y, k=5, seed=0)
    validated = np.concatenate([test for _, test in splits])
    assert sorted(validated) == list(range(len(y)))
    for train, test in splits:
        assert not set(train) & set(test) and len(train) + len(test) == len(y)
        assert np.bincount(y[test], minlength=3).tolist() == [18, 2, 1]


def test_grouped_folds_keep_each_episode_on_one_side():
    groups = np.repeat(np.arange(10), np.arange(1, 11))  # episode e has e + 1 steps
    y = np.zeros(len(groups), dtype=int)
    splits = folds.kfold(y, k=5, seed=1, groups=groups)
    for train, test in splits:
        assert not set(groups[train]) & set(groups[test])
    sizes = [len(test) for _, test in splits]
    assert max(sizes) - min(sizes) <= 2  # largest episodes first, each to the lightest fold
    with pytest.raises(ValueError):
        folds.kfold(y[:3], k=5, groups=groups[:3])


def test_oversampling_balances_the_classes_and_keeps_every_row():
    y = np.array([0] * 50 + [1] * 7 + [2] * 2)
    index = folds.oversample(y, seed=0)
    assert np.bincount(y[index]).tolist() == [50, 50, 50]
    assert set(index) == set(range(len(y)))
    weights = folds.copies(index, len(y))
    assert weights[:50].tolist() == [1.0] * 50 and weights.sum() == 150
    assert not np.array_equal(index, folds.oversample(y, seed=1))
