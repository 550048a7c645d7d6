"""A fitted IRL reward saved for learners: `twin irl hallway DATASET --reward linear --out DIR` writes it.

    DIR/reward.json   scenario, learner, features, classes, the standardisation (mean, sd)
    DIR/reward.npz    theta, the (n + 1) x classes matrix of the linear reward (bias row last)

R(s, a) = [standardise(X_s), 1] . theta_a (policies.irl.linear): the reward of playing sound a in the state
whose study features (policies.irl.dataset.FEATURES, in that order) are X_s. Fitted on the whole dataset,
after the cross-validation (whose folds only score it), oversampled as the run was (not with
--no-oversample).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from policies.irl import dataset as dataset_module
from policies.irl.folds import copies, oversample
from twin.errors import TwinError
from twin.scenarios.hallway import observation

REWARD_JSON, REWARD_NPZ = "reward.json", "reward.npz"
SCENARIO = "hallway"


@dataclass
class LinearReward:
    theta: np.ndarray  # (n + 1, classes)
    mean: np.ndarray  # (n,)
    sd: np.ndarray  # (n,)
    features: tuple[str, ...]
    classes: int = 7

    def features_of(self, vector: np.ndarray) -> np.ndarray:
        """The study features of one hallway observation vector (twin.scenarios.hallway.observation), as the
        dataset's columns."""
        return features_of(vector, self.features)

    def rewards(self, X: np.ndarray) -> np.ndarray:
        """R(s, a) for every row of X (raw features) and every sound: (rows, classes)."""
        X = (np.atleast_2d(np.asarray(X, dtype=np.float64)) - self.mean) / self.sd
        return np.hstack([X, np.ones((len(X), 1))]) @ self.theta

    def save(self, folder: Path) -> None:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        np.savez(folder / REWARD_NPZ, theta=self.theta, mean=self.mean, sd=self.sd)
        (folder / REWARD_JSON).write_text(json.dumps({"scenario": SCENARIO, "learner": "linear",
                                                      "features": list(self.features), "classes": self.classes,
                                                      "columns": int(len(self.mean))}, indent=1) + "\n")


def features_of(vector: np.ndarray, features: tuple[str, ...]) -> np.ndarray:
    v = np.asarray(vector, dtype=np.float32)
    parts = {"keypoints": v[observation.KEYPOINTS], "blocked_path": v[[observation.BLOCKED]],
             "speaking": v[[observation.SPEAKING]], "odometry": v[observation.ODOMETRY]}
    return np.concatenate([parts[f] for f in dataset_module.FEATURES if f in features])


def fit_whole(demos, l2: float = 1e-4, iterations: int = 200, seed: int = 0, oversampled: bool = True) -> LinearReward:
    """The linear reward fitted on all of `demos` (7 sounds; randomly oversampled unless `oversampled` is False)."""
    from policies.irl import linear

    if demos.with_history:
        raise TwinError("a reward for learners is fitted on the study's features only (leave out --history)")
    mean = demos.X.mean(axis=0).astype(np.float64)
    sd = demos.X.std(axis=0).astype(np.float64)
    sd[sd < 1e-8] = 1.0
    X = linear.with_bias(((demos.X - mean) / sd).astype(np.float64))
    weights = copies(oversample(demos.y, seed), len(demos.y)) if oversampled else None
    theta = linear.fit(X, demos.y, 7, weights, l2, iterations)
    return LinearReward(theta, mean, sd, tuple(demos.features))


def load(folder: Path) -> LinearReward:
    """The reward `twin irl --out` saved in `folder`; a TwinError naming the problem otherwise."""
    folder = Path(folder)
    if not folder.is_dir():
        raise TwinError(f"no reward folder {folder} (give the --out folder of twin irl hallway --reward linear)")
    meta_file, weights = folder / REWARD_JSON, folder / REWARD_NPZ
    if not meta_file.is_file() or not weights.is_file():
        raise TwinError(f"{folder} holds no fitted reward ({REWARD_JSON} and {REWARD_NPZ}; written by twin irl "
                        f"hallway --reward linear with 7 classes)")
    try:
        meta = json.loads(meta_file.read_text())
        saved = np.load(weights)
        theta, mean, sd = saved["theta"], saved["mean"], saved["sd"]
    except (ValueError, KeyError, OSError) as error:
        raise TwinError(f"{folder}: its reward is broken ({error})") from None
    if meta.get("scenario") != SCENARIO:
        raise TwinError(f"{folder} is a reward of the {meta.get('scenario')!r} scenario, not {SCENARIO}")
    if meta.get("learner") != "linear" or meta.get("classes") != 7:
        raise TwinError(f"{folder}: only the linear reward over the 7 sounds drives a learner, this is "
                        f"{meta.get('learner')} over {meta.get('classes')} classes")
    features = tuple(meta.get("features", ()))
    if any(f not in dataset_module.FEATURES for f in features) or not features:
        raise TwinError(f"{folder}: its features {list(features)} are not the study's")
    columns = len(features_of(np.zeros(observation.SIZE), features))
    if theta.shape != (columns + 1, 7) or mean.shape != (columns,) or sd.shape != (columns,):
        raise TwinError(f"{folder}: its reward has {theta.shape[0] - 1} feature columns, the hallway env gives "
                        f"{columns} for {', '.join(features)}")
    return LinearReward(theta, mean, sd, features)
