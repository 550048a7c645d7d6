"""The hallway study's evaluation (section 4.3): a learner cross-validated over K folds, scored after
every epoch by accuracy and macro-averaged precision, with intervals across folds; its figures 13-17.

A run: the labels (7 sounds, or 3 groups, optionally adjusted), the folds, and per fold: standardise
the features on the training fold, oversample it, train epoch by epoch and score the validation fold
after each epoch. The result is a JSON-ready dict; `plot` draws its curves.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from tqdm import tqdm

from policies.irl import labels, scores
from policies.irl.dataset import Demonstrations
from policies.irl.folds import SPLITS, copies, kfold, oversample
from twin.errors import TwinError

LEARNERS = ("linear", "ann", "bc")
EPOCHS = {"linear": 200, "ann": 100, "bc": 50}  # each learner's default: L-BFGS-B iterations, epochs, trees
ADJUST_ITERATIONS = 200  # L-BFGS-B iterations of the adjustment's logistic model, whatever the learner's epochs


@dataclass(frozen=True)
class Options:
    """learner: 'linear' (MaxEnt IRL, L-BFGS-B), 'ann' (MaxEnt IRL, the study's network) or 'bc' (cloning);
    classes: 7 sounds or 3 groups; adjust: the study's confidence-interval label adjustment (3 classes);
    literal_adjust: its case equation as printed (labels.adjust); folds: K; epochs: T (L-BFGS-B
    iterations, ANN epochs, trees of the cloned forest); split: 'episodes' (whole episodes per fold) or 'rows' (the
    study's, rows dealt by class); oversample: random oversampling of each training fold; seed: of
    folds, oversampling and initial weights; l2: the linear reward's ridge coefficient."""

    learner: str = "linear"
    classes: int = 7
    adjust: bool = False
    literal_adjust: bool = False
    folds: int = 5
    epochs: int = 100
    split: str = "episodes"
    oversample: bool = True
    seed: int = 0
    l2: float = 1e-4

    def check(self, demos: Demonstrations) -> None:
        if self.learner not in LEARNERS:
            raise TwinError(f"learner must be one of {', '.join(LEARNERS)}, got {self.learner!r}")
        if self.classes not in (3, 7):
            raise TwinError(f"--classes must be 7 (the sounds) or 3 (no_sound, positive_sound, other), "
                            f"got {self.classes}")
        if self.literal_adjust and not self.adjust:
            raise TwinError("--literal-adjust is a reading of --adjust: give both")
        if self.adjust and self.classes != 3:
            raise TwinError("--adjust is the study's adjustment of the 3-class labels: give --classes 3 with it")
        if self.split not in SPLITS:
            raise TwinError(f"--split must be one of {', '.join(SPLITS)}, got {self.split!r}")
        if self.folds < 2:
            raise TwinError(f"--folds must be at least 2, got {self.folds}")
        if self.split == "episodes" and demos.episodes < self.folds:
            raise TwinError(f"{demos.name} has {demos.episodes} episodes, too few for {self.folds} folds of whole "
                            f"episodes (record more, or --split rows)")
        if self.split == "rows" and len(demos.y) < self.folds:
            raise TwinError(f"{demos.name} has {len(demos.y)} steps, too few for {self.folds} folds")


def scale(train: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The training rows' column means and sds (constant columns: sd 1)."""
    mean = train.mean(axis=0)
    sd = train.std(axis=0)
    sd[sd < 1e-8] = 1.0
    return mean, sd


def standardise(train: np.ndarray, *others: np.ndarray) -> list[np.ndarray]:
    """Every array scaled by the training fold's column means and sds (constant columns: sd 1)."""
    mean, sd = scale(train)
    return [((a - mean) / sd).astype(np.float32) for a in (train, *others)]


def targets(demos: Demonstrations, options: Options) -> np.ndarray:
    """The labels learnt and scored: the sounds, their groups, or the adjusted groups.

    The adjustment's logistic model f is fitted on the whole dataset, oversampled, as in the study (which
    then cross-validates on the adjusted labels: its scores measure agreement with labels partly made
    by a model of the same features)."""
    if options.classes == 7:
        return demos.y.copy()
    grouped = labels.group(demos.y)
    if not options.adjust:
        return grouped
    from policies.irl import linear

    (X,) = standardise(demos.X)
    X = linear.with_bias(X)
    theta = linear.fit(X, grouped, 3, copies(oversample(grouped, options.seed), len(grouped)), options.l2,
                       ADJUST_ITERATIONS)
    logits = linear.rewards(theta, X)
    probabilities = np.exp(logits - logits.max(axis=1, keepdims=True))
    probabilities /= probabilities.sum(axis=1, keepdims=True)
    return labels.adjust(grouped, probabilities, literal=options.literal_adjust)


def _linear_fold(X_train, y_train, X_test, weights, options, score):
    from policies.irl import linear

    X_train, X_test = linear.with_bias(X_train), linear.with_bias(X_test)
    linear.fit(X_train, y_train, options.classes, weights, options.l2, options.epochs,
               each_iteration=lambda t, theta: score(np.argmax(linear.rewards(theta, X_test), axis=1)))


def _ann_fold(X_train, y_train, X_test, pool, options, score, fold):
    import torch

    from policies.irl.ann import AnnReward

    model = AnnReward(X_train.shape[1], options.classes, seed=options.seed * 100 + fold)
    X_t, y_t, X_v = torch.from_numpy(X_train), torch.from_numpy(y_train), torch.from_numpy(X_test)
    for _ in range(options.epochs):
        model.epoch(X_t, y_t, pool, size=len(y_train))  # an epoch: as many draws as the fold has rows
        score(np.argmax(model.rewards(X_v), axis=1))


def _bc_fold(X_train, y_train, X_test, weights, options, score, fold):
    from policies.irl.cloning import ClonedSounds

    model = ClonedSounds(options.epochs, seed=options.seed * 100 + fold).fit(X_train, y_train, weights)
    for predicted in model.staged_predictions(X_test):
        score(predicted)


def cross_validate(demos: Demonstrations, options: Options, progress: bool | None = None) -> dict:
    """The run's figures: per-epoch accuracy and macro precision (mean and 95 % interval across folds),
    the last epoch's per-class precision and recall, and for 7 sounds the macro precision over their
    3 groups as well."""
    options.check(demos)
    started = time.monotonic()
    truth = targets(demos, options)
    folds = kfold(truth, options.folds, options.seed, demos.episode if options.split == "episodes" else None)
    names = labels.class_names(options.classes)
    curves = {"accuracy": [], "macro_precision": []}
    last = []
    for fold, (train, test) in enumerate(tqdm(folds, desc=f"{options.learner} folds", unit="fold",
                                              disable=not progress if progress is not None else None)):
        X_train, X_test = standardise(demos.X[train], demos.X[test])
        y_train, y_test = truth[train], truth[test]
        pool = oversample(y_train, options.seed + fold) if options.oversample else np.arange(len(y_train))
        weights = copies(pool, len(y_train))
        fold_acc, fold_prec, predictions = [], [], []

        def score(predicted, y_test=y_test, fold_acc=fold_acc, fold_prec=fold_prec, predictions=predictions):
            fold_acc.append(scores.accuracy(y_test, predicted))
            fold_prec.append(scores.macro_precision(y_test, predicted, options.classes))
            predictions[:] = [predicted]

        if options.learner == "linear":
            _linear_fold(X_train, y_train, X_test, weights, options, score)
        elif options.learner == "ann":
            _ann_fold(X_train, y_train, X_test, pool, options, score, fold)
        else:
            _bc_fold(X_train, y_train, X_test, weights, options, score, fold)
        curves["accuracy"].append(fold_acc)
        curves["macro_precision"].append(fold_prec)
        last.append((y_test, predictions[0]))
    return _summary(demos, options, truth, names, curves, last, time.monotonic() - started)


def _summary(demos, options, truth, names, curves, last, seconds) -> dict:
    # L-BFGS-B may stop before its iteration limit: a fold's curve then holds its last value onwards
    epochs = max(len(c) for c in curves["accuracy"])
    for key in curves:
        curves[key] = [c + [c[-1]] * (epochs - len(c)) for c in curves[key]]
    per_epoch = {key: [scores.across_folds([c[t] for c in curves[key]]) for t in range(epochs)] for key in curves}
    final = {
        "accuracy": scores.across_folds([scores.accuracy(y, p) for y, p in last]),
        "macro_precision": scores.across_folds([scores.macro_precision(y, p, len(names)) for y, p in last]),
        "precision": dict(zip(names, np.mean([scores.precisions(y, p, len(names)) for y, p in last], axis=0).tolist())),
        "recall": dict(zip(names, np.mean([scores.recalls(y, p, len(names)) for y, p in last], axis=0).tolist())),
    }
    # rows: the true class, columns: the predicted, summed over the folds' validation sets
    final["confusion"] = sum(np.bincount(len(names) * y + p, minlength=len(names) ** 2).reshape(len(names), -1)
                             for y, p in last).tolist()
    if options.classes == 7:  # the same predictions, scored over the study's 3 groups
        final["macro_precision_3"] = scores.across_folds(
            [scores.macro_precision(labels.group(y), labels.group(p), 3) for y, p in last])
    counts = np.bincount(truth, minlength=len(names))
    return {
        "dataset": demos.name, "episodes": demos.episodes, "steps": int(len(truth)),
        "features": list(demos.features) + [f"history.{name}" for name in demos.with_history],
        "feature_count": int(demos.X.shape[1]), "label": demos.label,
        "options": asdict(options), "classes": list(names),
        "class_balance": {n: float(c / counts.sum()) for n, c in zip(names, counts)},
        "epochs": epochs, "per_epoch": per_epoch, "final": final, "wall_time_s": round(seconds, 1),
    }


def plot(result: dict, out: Path) -> list[Path]:
    """Accuracy and macro precision against the epoch, the mean over folds with its 95 % band (the study's
    Figures 13/15 and 14/16/17); returns the two PNGs' paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    o = result["options"]
    what = {"linear": "MaxEnt IRL, linear reward (L-BFGS-B iterations)", "ann": "MaxEnt IRL, ANN reward",
            "bc": "behaviour cloning (random forest, epoch = trees)"}[o["learner"]]
    classes = f"{o['classes']} classes" + (", adjusted labels" if o["adjust"] else "")
    paths = []
    for key, label, chance in (("accuracy", "accuracy", None), ("macro_precision", "macro-averaged precision",
                                                                    1 / o["classes"])):
        figure, axes = plt.subplots(figsize=(6, 3.6))
        t = np.arange(result["epochs"])
        mean = np.array([e["mean"] for e in result["per_epoch"][key]])
        low = np.clip([e["low"] for e in result["per_epoch"][key]], 0, 1)
        high = np.clip([e["high"] for e in result["per_epoch"][key]], 0, 1)
        axes.fill_between(t, low, high, alpha=0.25, label=f"95 % interval over {o['folds']} folds")
        axes.plot(t, mean, label="mean over folds")
        if chance is not None:
            axes.axhline(chance, color="grey", linestyle=":", label=f"1/{o['classes']} (chance)")
        axes.set_xlabel("epoch")
        axes.set_ylabel(label)
        axes.set_ylim(0, 1.02)
        axes.set_title(f"{what}\n{classes}, {result['steps']} steps, split by {o['split']}", fontsize=9)
        axes.legend(fontsize=8, loc="lower right")
        figure.tight_layout()
        path = out / f"{key.replace('_', '-')}.png"
        figure.savefig(path, dpi=110)
        plt.close(figure)
        paths.append(path)
    return paths


def report(result: dict) -> str:
    """A run's figures as a few lines: the last epoch's accuracy and macro precision with their intervals."""
    o, f = result["options"], result["final"]

    def interval(entry):
        return f"{entry['mean']:.3f} [{entry['low']:.3f}, {entry['high']:.3f}]"

    classes = f"{o['classes']} classes" + (" (adjusted)" if o["adjust"] else "")
    lines = [f"{o['learner']} on {result['steps']} steps of {result['episodes']} episodes, {classes}, "
             f"{o['folds']} folds by {o['split']}, {result['epochs']} epochs, seed {o['seed']} "
             f"({result['wall_time_s']:.0f} s)",
             f"  accuracy         {interval(f['accuracy'])}  (mean over folds, 95 % interval)",
             f"  macro precision  {interval(f['macro_precision'])}"]
    if "macro_precision_3" in f:
        lines.append(f"  over 3 groups    {interval(f['macro_precision_3'])}")
    lines.append("  precision  " + ", ".join(f"{n} {v:.2f}" for n, v in f["precision"].items()))
    lines.append("  recall     " + ", ".join(f"{n} {v:.2f}" for n, v in f["recall"].items()))
    return "\n".join(lines)
