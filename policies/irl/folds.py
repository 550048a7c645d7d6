"""K-fold cross-validation splits and random oversampling (the hallway study, section 4.3 and 4.3's
oversampling against the 92 % no_sound imbalance)."""

from __future__ import annotations

import numpy as np

SPLITS = ("episodes", "rows")


def kfold(y: np.ndarray, k: int = 5, seed: int = 0, groups: np.ndarray | None = None
          ) -> list[tuple[np.ndarray, np.ndarray]]:
    """The study's folds F_1..F_K as (training T_k, validation F_k) index pairs; every row is validated once.

    y: (N,) labels; k: folds; seed: of the shuffle; groups: (N,) e.g. each row's episode. Without
    groups the rows are dealt to the folds class by class (stratified), so every fold holds about 1/k of
    each sound. With groups whole groups are dealt (largest first, each to the fold with the fewest
    rows): the steps of one episode, which are near copies of each other, never sit on both sides.
    """
    y = np.asarray(y)
    rng = np.random.default_rng(seed)
    fold_of = np.empty(len(y), dtype=np.int64)
    if groups is None:
        for label in np.unique(y):
            rows = rng.permutation(np.flatnonzero(y == label))
            # start each class at a random fold so the remainders do not all land in fold 0
            fold_of[rows] = (np.arange(len(rows)) + rng.integers(k)) % k
    else:
        groups = np.asarray(groups)
        names, sizes = np.unique(groups, return_counts=True)
        if len(names) < k:
            raise ValueError(f"{len(names)} groups cannot make {k} folds")
        order = rng.permutation(len(names))
        order = order[np.argsort(-sizes[order], kind="stable")]
        load = np.zeros(k, dtype=np.int64)
        for g in order:
            f = int(np.argmin(load))
            fold_of[groups == names[g]] = f
            load[f] += sizes[g]
    return [(np.flatnonzero(fold_of != f), np.flatnonzero(fold_of == f)) for f in range(k)]


def oversample(y: np.ndarray, seed: int = 0) -> np.ndarray:
    """Random oversampling: row indices into y in which every class present is as frequent as the largest.

    Every row appears once; a smaller class's rows are then drawn again at random, with replacement,
    until it has as many as the largest class. The indices are in random order.
    """
    y = np.asarray(y)
    rng = np.random.default_rng(seed)
    labels, counts = np.unique(y, return_counts=True)
    target = counts.max()
    chosen = [np.arange(len(y))]
    for label, count in zip(labels, counts):
        if count < target:
            chosen.append(rng.choice(np.flatnonzero(y == label), size=target - count, replace=True))
    return rng.permutation(np.concatenate(chosen))


def copies(indices: np.ndarray, n: int) -> np.ndarray:
    """How often each of n rows appears in `indices`: an oversampled set as per-row weights, so a loss
    summed over the weights equals the loss summed over the oversampled rows."""
    return np.bincount(indices, minlength=n).astype(np.float64)
