"""twin irl and twin bc end to end on a small recording: cross-validated, scored per epoch, plotted."""

import json

import numpy as np

from policies.irl import dataset, study
from tests.helpers import run_twin


def test_irl_linear_writes_per_epoch_scores_and_figures(small_dataset, tmp_path):
    out = tmp_path / "linear"
    result = run_twin("irl", "hallway", small_dataset, "--reward", "linear", "--epochs", "8", "--folds", "3",
                      "--out", str(out), check=True)
    assert "macro precision" in result.stdout and "over 3 groups" in result.stdout
    figures = json.loads((out / "results.json").read_text())
    assert figures["options"]["learner"] == "linear" and figures["feature_count"] == 507
    assert len(figures["per_epoch"]["macro_precision"][0]["folds"]) == 3
    assert 1 < figures["epochs"] <= 8
    assert sum(figures["class_balance"].values()) == 1.0 or abs(sum(figures["class_balance"].values()) - 1) < 1e-9
    assert (out / "accuracy.png").stat().st_size > 0 and (out / "macro-precision.png").stat().st_size > 0


def test_ann_three_classes_adjusted_and_the_baseline(small_dataset, tmp_path):
    demos = dataset.load(small_dataset)
    ann = study.cross_validate(demos, study.Options(learner="ann", classes=3, adjust=True, folds=3, epochs=2),
                               progress=False)
    assert ann["classes"] == ["no_sound", "positive_sound", "other"] and ann["epochs"] == 2
    grouped = np.bincount(demos.y > 0)[1] / len(demos.y)
    # the adjustment only adds sound labels
    assert 1 - ann["class_balance"]["no_sound"] >= grouped - 1e-12
    bc = study.cross_validate(demos, study.Options(learner="bc", folds=3, epochs=3, split="rows"), progress=False)
    assert bc["epochs"] == 3 and set(bc["final"]["precision"]) == set(dataset.SOUNDS)
    assert 0 <= bc["final"]["macro_precision"]["mean"] <= 1


def test_options_that_do_not_fit_are_refused(small_dataset):
    result = run_twin("irl", "hallway", small_dataset, "--classes", "7", "--adjust")
    assert result.returncode == 1 and "give --classes 3 with it" in result.stderr
    result = run_twin("irl", "hallway", small_dataset, "--classes", "3", "--literal-adjust")
    assert result.returncode == 1 and "give both" in result.stderr
    result = run_twin("irl", "hallway", small_dataset, "--folds", "7")
    assert result.returncode == 1 and "too few for 7 folds of whole episodes" in result.stderr
    result = run_twin("irl", "home", small_dataset)
    assert result.returncode == 2 and "invalid choice: 'home'" in result.stderr
