"""Reading a recorded dataset as the study's features and labels, and refusing one that is not it."""

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest

from policies.irl import dataset
from tests.helpers import run_twin
from twin.errors import TwinError


def test_held_labels_last_while_the_sound_plays():
    decisions = np.array([0, 2, 0, 0, 0, 0, 5, 0, 6, 0, 0, 0, 0])
    assert dataset.held_labels(decisions, 3).tolist() == [0, 2, 2, 2, 0, 0, 5, 5, 6, 6, 6, 0, 0]
    assert dataset.hold_steps(0.1) == 12  # the speaker's 1.2 s


def _signals(blocked, speaking):
    return {"blocked_path": np.asarray(blocked, np.float32), "speaking": np.asarray(speaking, np.float32)}


def test_history_counts_the_seconds_since_a_signal_rose():
    signal = np.array([0, 1, 1, 0, 1, 1, 1, 0, 0])
    both = dataset.history(_signals(signal, np.zeros(9)), 0.5)  # capped at 10 s = 20 steps
    assert both[:, 0].tolist() == [10.0, 0.0, 0.5, 1.0, 0.0, 0.5, 1.0, 1.5, 2.0] and set(both[:, 1]) == {10.0}
    capped = dataset.history(_signals(np.r_[1, np.zeros(24)], np.r_[np.zeros(3), 1, 1, np.zeros(20)]), 0.5)
    assert capped[[0, 19, 20, 24], 0].tolist() == [0.0, 9.5, 10.0, 10.0]  # saturates at HISTORY_CAP_S
    assert capped[:, 1].tolist() == [10.0] * 3 + [min(10.0, 0.5 * k) for k in range(22)]  # since it rose, not fell
    assert dataset.history(_signals(np.zeros(0), np.zeros(0)), 0.5).shape == (0, 2)


def _person(depth, pixel_x=320.0):
    """A keypoint block with one person seen at `depth` m (every part), or nobody if depth is None."""
    block = np.zeros((5, 25, 4), np.float32)
    if depth is not None:
        block[0, :, 0], block[0, :, 2], block[0, :, 3] = pixel_x, depth, 0.8
    return block


def test_since_stopped_counts_from_when_a_person_walking_away_stops():
    # dt 0.1 s; the robot follows at 0.6 m/s. Steps 0-9 the person keeps the distance (walks away at
    # 0.6 m/s); steps 10-19 they stand (the distance closes 0.06 m a step); a blocker walks towards the
    # robot (steps 20-29) and stands (30-39); then nobody.
    depths = [2.3] * 10 + [2.3 - 0.06 * k for k in range(1, 11)] + [3.0 - 0.12 * k for k in range(10)] \
        + [1.8 - 0.06 * k for k in range(10)] + [None] * 5
    steps = len(depths)
    observed = {**_signals(np.zeros(steps), np.zeros(steps)), "keypoints": np.stack([_person(d) for d in depths]),
                "odometry": np.tile(np.float32([0, 0, 0, 0.6, 0]), (steps, 1))}
    since = dataset.history(observed, 0.1, ("since_stopped",))[:, 0]
    assert since.shape == (steps,)
    assert set(since[:10]) == {10.0}  # never stopped yet
    assert since[10] == 0.0 and since[19] == pytest.approx(0.9)  # the stop seen at its first step
    # the blocker walks towards the robot (a jump of 1.3 m is someone else: no speed read), then stands
    # without having walked away: no new stop
    assert since[20:].tolist() == pytest.approx([1.0 + 0.1 * k for k in range(steps - 20)])
    three = dataset.history(observed, 0.1, ("since_blocked", "since_speaking", "since_stopped"))
    assert three.shape == (steps, 3) and np.array_equal(three[:, 2], since)
    # unanswered: the stop's count until a sound begins after it (from 0.2 s before it was seen on)
    for onset, answered in ((8, True), (7, False), (15, True)):
        speaking = np.zeros(steps)
        speaking[onset:onset + 3] = 1
        unanswered = dataset.history({**observed, "speaking": speaking}, 0.1, ("unanswered_stop",))[:, 0]
        if answered:
            assert set(unanswered[max(onset, 10):]) == {10.0}
            assert unanswered[10:onset].tolist() == pytest.approx(since[10:onset].tolist())
        else:
            assert unanswered[10:].tolist() == pytest.approx(since[10:].tolist())  # began before the stop
    assert dataset.history_of(True) == dataset.DEFAULT_HISTORY and dataset.history_of(False) == ()
    assert dataset.history_of(["since_stopped", "since_blocked"]) == ("since_blocked", "since_stopped")
    with pytest.raises(TwinError, match="unknown history feature.*since_moved"):
        dataset.history_of(["since_moved"])
    with pytest.raises(TwinError, match=r"unknown history feature\(s\) \['a'\]"):
        dataset.history_of([["a"]])  # a TOML list in the list: named, not a traceback
    with pytest.raises(TwinError, match="read the keypoints and the odometry's speed"):
        dataset.History(0.1, ("since_stopped",)).observe(0.0, 0.0)


def test_history_online_is_the_recorded_history_again():
    # a learner on a reward with history computes the columns step by step; they must be the fitted ones
    rng = np.random.default_rng(3)
    blocked, speaking = (rng.random(300) < 0.3).astype(np.float32), (rng.random(300) < 0.5).astype(np.float32)
    keypoints = np.stack([_person(2.0 + 0.05 * np.sin(t / 5.0) * 20, 320 + t % 7) for t in range(300)])
    speed = np.float32(0.5 + 0.2 * np.cos(np.arange(300) / 9.0))
    names = tuple(dataset.HISTORY)
    past = dataset.History(0.1, names)
    online = np.array([past.observe(b, s, k, v) for b, s, k, v in zip(blocked, speaking, keypoints, speed)])
    past.reset()
    again = np.array([past.observe(b, s, k, v) for b, s, k, v in zip(blocked, speaking, keypoints, speed)])
    odometry = np.zeros((300, 5), np.float32)
    odometry[:, 3] = speed
    recorded = dataset.history({**_signals(blocked, speaking), "keypoints": keypoints, "odometry": odometry}, 0.1,
                               names)
    assert online.tobytes() == recorded.tobytes() == again.tobytes()
    assert online.max() == np.float32(10.0) and 0.0 in online[:, 0] and 0.0 in online[:, 2]


def test_features_and_labels_of_a_recording(small_dataset):
    demos = dataset.load(small_dataset)
    assert demos.X.shape == (6 * 300, 507) and demos.episodes == 6
    assert len(dataset.feature_names(demos.features)) == 507
    assert dataset.feature_names(demos.features)[3] == "person0.nose.score"
    decided = dataset.load(small_dataset, label="decision")
    sounds = decided.y > 0
    # every decided sound is held for 12 steps (1.2 s) unless the episode ends or another comes first
    assert (demos.y > 0).sum() > sounds.sum() > 0
    assert np.array_equal(demos.y[sounds], decided.y[sounds])
    assert dataset.load(small_dataset, with_history=True).X.shape[1] == 509
    stopped = dataset.load(small_dataset, with_history=dataset.HISTORY)
    assert stopped.X.shape[1] == 511 and stopped.with_history == tuple(dataset.HISTORY)
    assert dataset.feature_names(stopped.features, stopped.with_history)[-2:] == ["history.since_stopped",
                                                                                 "history.unanswered_stop"]
    without = dataset.load(small_dataset, features=("keypoints", "blocked_path", "odometry"))
    assert without.X.shape[1] == 506 and "speaking" not in without.features


def _copy(source: str, tmp_path: Path) -> Path:
    target = tmp_path / "copy"
    shutil.copytree(source, target)
    return target


def _edit_metadata(folder: Path, **changes) -> None:
    path = folder / "data" / "metadata.json"
    metadata = json.loads(path.read_text())
    metadata.update(changes)
    path.write_text(json.dumps(metadata))


def _refused(folder, *args) -> str:
    result = run_twin("irl", "hallway", str(folder), "--epochs", "1", *args)
    assert result.returncode == 1, result.stderr
    assert "Traceback" not in result.stderr and len(result.stderr.strip().splitlines()) == 1
    return result.stderr


def test_another_scenarios_dataset_is_refused(small_dataset, tmp_path):
    folder = _copy(small_dataset, tmp_path)
    _edit_metadata(folder, dataset_id="twin/reaching-demonstrator-v0")
    assert "is the dataset twin/reaching-demonstrator-v0, not the hallway demonstrations" in _refused(folder)


def test_another_version_is_refused(small_dataset, tmp_path):
    folder = _copy(small_dataset, tmp_path)
    _edit_metadata(folder, dataset_id="twin/hallway-demonstrator-v3")
    assert "is version 3 of the hallway demonstrations" in _refused(folder)


def test_an_empty_dataset_is_refused(small_dataset, tmp_path):
    folder = _copy(small_dataset, tmp_path)
    _edit_metadata(folder, total_episodes=0, total_steps=0)
    assert "is empty (0 episodes, 0 steps)" in _refused(folder)
    with h5py.File(folder / "data" / "main_data.hdf5", "w"):
        pass  # no episodes at all, whatever the metadata says
    _edit_metadata(folder, total_episodes=6, total_steps=1800)
    with pytest.raises(TwinError, match="is empty"):
        dataset.load(folder)


def test_a_feature_set_other_than_the_envs_is_refused(small_dataset, tmp_path):
    folder = _copy(small_dataset, tmp_path)
    metadata = json.loads((folder / "data" / "metadata.json").read_text())
    space = json.loads(metadata["observation_space"])
    space["subspaces"]["keypoints"]["shape"] = [5, 18, 4]  # OpenPose's COCO-18 body model, not BODY_25
    _edit_metadata(folder, observation_space=json.dumps(space))
    assert "its 'keypoints' has shape (5, 18, 4), twin/Hallway-v0's has (5, 25, 4)" in _refused(folder)
    del space["subspaces"]["speaking"]
    space["subspaces"]["keypoints"]["shape"] = [5, 25, 4]
    _edit_metadata(folder, observation_space=json.dumps(space))
    assert "its observations lack 'speaking'" in _refused(folder)


def test_a_folder_that_is_no_dataset_is_refused(tmp_path):
    assert "is not a Minari dataset" in _refused(tmp_path)
    assert "no dataset folder" in _refused(tmp_path / "nowhere")
