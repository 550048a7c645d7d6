"""Behaviour cloning of the sound choice: the baseline learner (the hallway study, section 4.1's
learning from demonstration as classification, pi: Z -> A).

In the study's MaxEnt IRL the demonstrator picks an action by a softmax of per-state rewards and no
dynamics enter the likelihood, so that likelihood is a softmax classifier's: cloning with the same model
(a linear or ANN softmax on the features) would be the IRL fit itself. The baseline is therefore another
kind of classifier, a random forest (scikit-learn's RandomForestClassifier), trained on the same
oversampled folds; its epochs are its trees (the forest of the first t trees after epoch t).
(Gradient-boosted trees, tried first, took about a second per tree on this machine's one core at the
study's scale: seven trees per round, too slow for a baseline.)
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np


class ClonedSounds:
    """trees: the forest's size (its epochs); seed: of the bootstrap and the features tried at each split;
    leaf: the fewest (weighted) samples in a leaf."""

    def __init__(self, trees: int = 50, seed: int = 0, leaf: int = 2) -> None:
        from sklearn.ensemble import RandomForestClassifier

        # one core (n_jobs=1): the machine's other core is not ours
        self.model = RandomForestClassifier(n_estimators=trees, max_features="sqrt", min_samples_leaf=leaf, n_jobs=1,
                                            random_state=seed)

    def fit(self, X: np.ndarray, y: np.ndarray, weights: np.ndarray | None = None) -> ClonedSounds:
        """X: (m, n) features; y: (m,) the demonstrated sounds; weights: oversampling copies of each row."""
        self.model.fit(X, y, sample_weight=weights)
        return self

    def staged_predictions(self, X: np.ndarray) -> Iterator[np.ndarray]:
        """The predicted sound (its label, as in y) of every row of X by the first 1, 2, ... trees: the
        forest's vote is the mean of its trees' class probabilities."""
        total = np.zeros((len(X), len(self.model.classes_)))
        for t, tree in enumerate(self.model.estimators_, start=1):
            total += tree.predict_proba(X)
            yield self.model.classes_[np.argmax(total / t, axis=1)].astype(np.int64)
