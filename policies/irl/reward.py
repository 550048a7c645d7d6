"""A fitted IRL reward saved for learners: `twin irl hallway DATASET --reward linear|ann --out DIR` writes it.

    DIR/reward.json   scenario, learner, features, history, classes, columns (and the ANN's layers)
    DIR/reward.npz    the standardisation (mean, sd) and the weights: theta, the (n + 1) x classes matrix
                      of the linear reward (bias row last), or the ANN's layers as `net.*` arrays

The linear reward R(s, a) = [standardise(X_s), 1] . theta_a (policies.irl.linear); the ANN reward R(s, a)
= r(standardise(X_s), a), the study's 64-28-64-128-64 network's output (policies.irl.ann). X_s are the
study features of the state (policies.irl.dataset.FEATURES, in that order), followed by the history
columns it was fitted with (policies.irl.dataset.HISTORY; --history: how long ago the path became blocked
and the speaker started; a learner keeps a policies.irl.dataset.History an episode to compute them). Fitted on the whole
dataset, after the cross-validation (whose folds only score it), oversampled as the run was (not with
--no-oversample), over the 7 sounds.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import numpy as np

from policies.irl import dataset as dataset_module
from policies.irl.folds import copies, oversample
from twin.errors import TwinError
from twin.scenarios.hallway import observation

REWARD_JSON, REWARD_NPZ = "reward.json", "reward.npz"
SCENARIO = "hallway"
LEARNERS = ("linear", "ann")
CLASSES = 7  # a reward drives a learner that chooses among the 7 sounds


@dataclass(kw_only=True)
class Reward:
    """What every saved reward has: the columns it reads and their standardisation. mean, sd: (n,);
    features: the study features it reads; history: the history columns that follow them (names of
    policies.irl.dataset.HISTORY)."""

    mean: np.ndarray
    sd: np.ndarray
    features: tuple[str, ...]
    history: tuple[str, ...] = ()
    classes: int = CLASSES
    learner: ClassVar[str] = ""  # reward.json's name of the kind

    def __post_init__(self) -> None:
        self.history = dataset_module.history_of(self.history)  # true: the two of `--history`

    def past(self, control_step: float) -> dataset_module.History:
        """A fresh History for one episode at `control_step` s a step (features_of ignores it if this reward
        does not read the past)."""
        return dataset_module.History(control_step, self.history or dataset_module.DEFAULT_HISTORY)

    def features_of(self, vector: np.ndarray, past: dataset_module.History | None = None) -> np.ndarray:
        """The reward's columns of one hallway observation vector (twin.scenarios.hallway.observation), as
        the dataset's. past: the episode's History (from `past()`), which this call advances by the
        observation; give every observation of the episode in order, once."""
        columns = features_of(vector, self.features)
        if not self.history:
            return columns
        if past is None:
            raise TwinError("this reward reads the episode's past: give features_of the episode's History")
        return np.concatenate([columns, past.observe_vector(vector)])

    def rewards(self, X: np.ndarray) -> np.ndarray:
        """R(s, a) for every row of X (raw columns) and every sound: (rows, classes)."""
        return self._of_standardised((np.atleast_2d(np.asarray(X, dtype=np.float64)) - self.mean) / self.sd)

    def log_policy(self, X: np.ndarray) -> np.ndarray:
        """log pi(a | s) = R(s, a) - log sum_a' exp R(s, a') for every row of X: the demonstrator's policy
        under the MaxEnt model (the study's Z_i), i.e. the reward with its level in each state removed.
        MaxEnt IRL of one decision a state fixes R only up to a constant per state; summed over an episode
        by a learner, that arbitrary constant rewards reaching states rather than choosing sounds."""
        R = self.rewards(X)
        top = R.max(axis=1, keepdims=True)
        return R - top - np.log(np.exp(R - top).sum(axis=1, keepdims=True))

    def advantage(self, X: np.ndarray) -> np.ndarray:
        """R(s, a) - max_a' R(s, a') for every row of X: the reward with its level in each state set so that
        its own choice scores 0 and every other sound less. Summed by a learner, no state is worth more
        than another when the learner chooses as the reward does, so it has no reason to steer the world
        (log pi instead makes the states where the demonstrator is uncertain cost)."""
        R = self.rewards(X)
        return R - R.max(axis=1, keepdims=True)

    def _of_standardised(self, Z: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _weights(self) -> dict[str, np.ndarray]:
        raise NotImplementedError

    def _meta(self) -> dict[str, Any]:
        return {}

    def save(self, folder: Path) -> None:
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        np.savez(folder / REWARD_NPZ, mean=self.mean, sd=self.sd, **self._weights())
        (folder / REWARD_JSON).write_text(json.dumps({"scenario": SCENARIO, "learner": self.learner,
                                                      "features": list(self.features), "history": list(self.history),
                                                      "classes": self.classes, "columns": int(len(self.mean)),
                                                      **self._meta()}, indent=1) + "\n")


@dataclass(kw_only=True)
class LinearReward(Reward):
    theta: np.ndarray  # (n + 1, classes)
    learner: ClassVar[str] = "linear"

    def _of_standardised(self, Z: np.ndarray) -> np.ndarray:
        return np.hstack([Z, np.ones((len(Z), 1))]) @ self.theta

    def _weights(self) -> dict[str, np.ndarray]:
        return {"theta": self.theta}


@dataclass(kw_only=True)
class NetworkReward(Reward):
    net: Any  # policies.irl.ann.RewardNet
    learner: ClassVar[str] = "ann"

    def _of_standardised(self, Z: np.ndarray) -> np.ndarray:
        import torch

        self.net.eval()
        with torch.no_grad():
            return self.net(torch.from_numpy(Z.astype(np.float32))).numpy().astype(np.float64)

    def _weights(self) -> dict[str, np.ndarray]:
        return {f"net.{k}": v.numpy() for k, v in self.net.state_dict().items()}

    def _meta(self) -> dict[str, Any]:
        return {"layers": list(self.net.layers)}


def features_of(vector: np.ndarray, features: tuple[str, ...]) -> np.ndarray:
    v = np.asarray(vector, dtype=np.float32)
    parts = {"keypoints": v[observation.KEYPOINTS], "blocked_path": v[[observation.BLOCKED]],
             "speaking": v[[observation.SPEAKING]], "odometry": v[observation.ODOMETRY]}
    return np.concatenate([parts[f] for f in dataset_module.FEATURES if f in features])


def fit_whole(demos, learner: str = "linear", epochs: int = 200, seed: int = 0, oversampled: bool = True,
              l2: float = 1e-4) -> Reward:
    """The reward fitted on all of `demos` over the 7 sounds (randomly oversampled unless `oversampled` is
    False; with the history columns if `demos` has them). learner: 'linear' (epochs: L-BFGS-B iterations;
    l2: its ridge term) or 'ann' (epochs: passes over the rows; seed: of its initial weights and batches)."""
    if learner not in LEARNERS:
        raise TwinError(f"a reward for learners is one of {', '.join(LEARNERS)}, got {learner!r}")
    from policies.irl.study import scale

    mean, sd = (a.astype(np.float64) for a in scale(demos.X))
    Z = (demos.X - mean) / sd
    pool = oversample(demos.y, seed) if oversampled else np.arange(len(demos.y))
    common = {"mean": mean, "sd": sd, "features": tuple(demos.features), "history": demos.with_history}
    if learner == "linear":
        from policies.irl import linear

        weights = copies(pool, len(demos.y)) if oversampled else None
        return LinearReward(theta=linear.fit(linear.with_bias(Z.astype(np.float64)), demos.y, CLASSES, weights, l2,
                                             epochs), **common)
    import torch

    from policies.irl.ann import AnnReward

    model = AnnReward(Z.shape[1], CLASSES, seed=seed)
    X, y = torch.from_numpy(Z.astype(np.float32)), torch.from_numpy(demos.y)
    for _ in range(epochs):
        model.epoch(X, y, pool, size=len(demos.y))  # as study.cross_validate trains a fold
    return NetworkReward(net=model.net, **common)


def is_reward(folder) -> bool:
    return (Path(folder) / REWARD_JSON).is_file()


def check_scenario(folder, scenario: str) -> None:
    """Refuses, in one line, a reward used as the policy of another scenario's run (its argmax is a sound)."""
    if scenario != SCENARIO:
        raise TwinError(f"{folder} is a reward of the {SCENARIO} scenario, not {scenario}")


def load(folder: Path) -> Reward:
    """The reward `twin irl --out` saved in `folder`; a TwinError naming the problem otherwise."""
    folder = Path(folder)
    if not folder.is_dir():
        raise TwinError(f"no reward folder {folder} (give the --out folder of twin irl hallway --reward linear|ann)")
    meta_file, weights = folder / REWARD_JSON, folder / REWARD_NPZ
    if not meta_file.is_file() or not weights.is_file():
        raise TwinError(f"{folder} holds no fitted reward ({REWARD_JSON} and {REWARD_NPZ}; written by twin irl "
                        f"hallway --reward linear|ann with 7 classes)")
    try:
        meta = json.loads(meta_file.read_text())
        saved = dict(np.load(weights))
        mean, sd = saved.pop("mean"), saved.pop("sd")
    except (ValueError, KeyError, OSError) as error:
        raise TwinError(f"{folder}: its reward is broken ({error})") from None
    if meta.get("scenario") != SCENARIO:
        raise TwinError(f"{folder} is a reward of the {meta.get('scenario')!r} scenario, not {SCENARIO}")
    learner = meta.get("learner")
    if learner not in LEARNERS or meta.get("classes") != CLASSES:
        raise TwinError(f"{folder}: a learner is driven by the linear or ANN reward over the 7 sounds, this is "
                        f"{learner} over {meta.get('classes')} classes")
    features = tuple(meta.get("features", ()))
    if any(f not in dataset_module.FEATURES for f in features) or not features:
        raise TwinError(f"{folder}: its features {list(features)} are not the study's")
    history = meta.get("history", False)  # true: the two of the rewards saved before the list
    if not isinstance(history, (bool, list)):
        raise TwinError(f"{folder}: its 'history' must be true, false or a list of history features, got {history!r}")
    try:
        history = dataset_module.history_of(history)
    except TwinError as error:
        raise TwinError(f"{folder}: {error}") from None
    columns = len(features_of(np.zeros(observation.SIZE), features)) + len(history)
    if mean.shape != (columns,) or sd.shape != (columns,):
        raise TwinError(f"{folder}: its reward has {len(mean)} feature columns, the hallway env gives "
                        f"{columns} for {', '.join(features + history)}")
    common = {"mean": mean, "sd": sd, "features": features, "history": history}
    try:
        return _weighted(learner, saved, meta, columns, common)
    except (KeyError, RuntimeError, ValueError, TypeError) as error:
        raise TwinError(f"{folder}: its {learner} reward's weights do not fit its {columns} columns "
                        f"({str(error).splitlines()[0]})") from None


def _weighted(learner: str, saved: dict, meta: dict, columns: int, common: dict) -> Reward:
    if learner == "linear":
        if saved["theta"].shape != (columns + 1, CLASSES):
            raise ValueError(f"theta is {saved['theta'].shape}")
        return LinearReward(theta=saved["theta"], **common)
    import torch

    from policies.irl.ann import RewardNet

    net = RewardNet(columns, CLASSES, tuple(int(n) for n in meta["layers"]))
    net.load_state_dict({k[len("net."):]: torch.from_numpy(v) for k, v in saved.items() if k.startswith("net.")})
    return NetworkReward(net=net, **common)
