"""The sound classes: the study's 7, their grouping into 3, and its confidence-interval label adjustment.

Section 4.3 of the hallway study groups the sounds into 'no_sound', 'positive_sound' (happy, hello) and
'other' (the rest), then adjusts the labels with a logistic model's class probabilities P (N x 3):
mu_k = mean_i P_ik, sigma_k = sd_i P_ik, and a sample's label becomes 'positive' or 'other' by where its
probability lies against mu_k +- 2 sigma_k.
"""

from __future__ import annotations

import numpy as np

from twin.scenarios.user_behaviour import SOUNDS

GROUPS = ("no_sound", "positive_sound", "other")
POSITIVE = ("happy", "hello")
NO_SOUND, POSITIVE_SOUND, OTHER = range(3)
# SOUNDS index -> GROUPS index
GROUP_OF = np.array([NO_SOUND if s == "no_sound" else POSITIVE_SOUND if s in POSITIVE else OTHER for s in SOUNDS])


def class_names(classes: int) -> tuple[str, ...]:
    """The names of 7 (the sounds) or 3 (the groups) classes."""
    if classes == len(SOUNDS):
        return tuple(SOUNDS)
    if classes == len(GROUPS):
        return GROUPS
    raise ValueError(f"classes must be {len(SOUNDS)} or {len(GROUPS)}, got {classes}")


def group(sounds: np.ndarray) -> np.ndarray:
    """Sound indices (0-6, SOUNDS' order) -> group indices (0 no_sound, 1 positive_sound, 2 other)."""
    return GROUP_OF[np.asarray(sounds, dtype=np.int64)]


def confidence_thresholds(probabilities: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The study's mu_k - 2 sigma_k and mu_k + 2 sigma_k per class (population sd, as in its equation).

    probabilities: (N, classes), each row a sample's P(y = k | x)."""
    mu = probabilities.mean(axis=0)
    sigma = probabilities.std(axis=0)
    return mu - 2 * sigma, mu + 2 * sigma


def adjust(labels: np.ndarray, probabilities: np.ndarray, literal: bool = False) -> np.ndarray:
    """The study's adjusted 3-class labels.

    labels: (N,) group indices; probabilities: (N, 3) a logistic model's P over GROUPS.

    literal=True applies the study's case equation as printed: 'positive' when P_positive lies within its
    mu +- 2 sigma, else 'other' when P_other does, else 'no_sound'. Most probabilities lie within two
    sd of their mean (at least 75 %, by Chebyshev), so this labels nearly every sample 'positive'.
    literal=False (the default) reads the interval as the study's text means it ("before and after a
    particular sound is played ... the probability of this sound ... should already be higher"): a
    sample becomes 'positive' (or 'other') when its probability of that class lies above mu + 2 sigma,
    and keeps its label otherwise, so the sounds' labels widen to the moments the model already rates
    like them and no demonstrated sound is lost.
    """
    labels = np.asarray(labels, dtype=np.int64)
    low, high = confidence_thresholds(probabilities)
    positive, other = probabilities[:, POSITIVE_SOUND], probabilities[:, OTHER]
    if literal:
        adjusted = np.full(len(labels), NO_SOUND)
        in_other = (low[OTHER] <= other) & (other <= high[OTHER])
        adjusted[in_other] = OTHER
        adjusted[(low[POSITIVE_SOUND] <= positive) & (positive <= high[POSITIVE_SOUND])] = POSITIVE_SOUND
        return adjusted
    adjusted = labels.copy()
    adjusted[(labels == NO_SOUND) & (other > high[OTHER])] = OTHER
    adjusted[(labels == NO_SOUND) & (positive > high[POSITIVE_SOUND])] = POSITIVE_SOUND
    return adjusted
