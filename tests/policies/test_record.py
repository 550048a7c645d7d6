"""`twin record hallway` saves (state, action) demonstrations as a Minari dataset."""

from pathlib import Path

import numpy as np

from policies.irl import dataset
from tests.helpers import run_twin


def test_record_writes_a_minari_dataset(tmp_path, user_fmu, monkeypatch):
    result = run_twin("record", "hallway", "--episodes", "2", "--steps", "120", "--out", str(tmp_path), check=True)
    assert result.stdout.strip().endswith("twin/hallway-demonstrator-v0")
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path))
    import minari

    dataset = minari.load_dataset("twin/hallway-demonstrator-v0")
    assert dataset.total_episodes == 2 and dataset.total_steps == 240
    episode = next(dataset.iterate_episodes())
    assert episode.observations["keypoints"].shape == (121, 5, 25, 4)
    assert episode.actions.shape == (120, 2)  # Hallway-v0's [sound, motion]
    assert (set(np.unique(episode.actions[:, 0])) <= set(range(7))
            and set(np.unique(episode.actions[:, 1])) <= set(range(5)))
    assert set(episode.infos) >= {"event", "actor_state", "tick", "sound_label"}
    assert np.array_equal(episode.infos["sound_label"][:120], episode.actions[:, 0])  # the demonstrator played
    again = run_twin("record", "hallway", "--episodes", "1", "--steps", "10", "--out", str(tmp_path))
    assert again.returncode == 1 and "already exists" in again.stderr


def _episodes(folder):
    import h5py

    with h5py.File(Path(folder) / "data" / "main_data.hdf5", "r") as data:
        return [(data[k]["actions"][:, 0], data[k]["infos"]["sound_label"][:len(data[k]["actions"])]) for k in data]


def test_a_learner_drives_and_the_demonstrator_labels_its_states(tmp_path, user_fmu):
    """DAgger's aggregation: the random robot plays its sounds, the labels are what the demonstrator would
    have played; with --beta 1 every step plays the demonstrator's sound, so the labels are the sounds."""
    common = ("record", "hallway", "--episodes", "2", "--steps", "300", "--pedestrians", "2", "--seed", "5")
    learnt = run_twin(*common, "--policy", "random", "--out", str(tmp_path / "learner"), check=True)
    mixed = run_twin(*common, "--policy", "random", "--beta", "1", "--out", str(tmp_path / "beta1"), check=True)
    played, labels = map(np.concatenate, zip(*_episodes(learnt.stdout.splitlines()[-1])))
    assert (played != labels).mean() > 0.5 and (labels > 0).sum() > 0  # random sounds; the demonstrator's few
    assert all(np.array_equal(p, q) for p, q in _episodes(mixed.stdout.splitlines()[-1]))
    demos = dataset.load([learnt.stdout.splitlines()[-1], mixed.stdout.splitlines()[-1]], label="decision")
    assert demos.episodes == 4 and demos.X.shape[0] == 4 * 300
    assert np.array_equal(demos.y[:600], labels)  # learnt from the labels, not from what was played
    bad = run_twin(*common, "--policy", "random", "--beta", "1.5", "--out", str(tmp_path / "bad"))
    assert bad.returncode == 1 and bad.stderr.strip() == "twin: error: --beta must be within [0, 1], got 1.5"
    remote = run_twin(*common, "--policy", "service:lab", "--out", str(tmp_path / "remote"))
    assert remote.returncode == 1 and "steps its policy in this process" in remote.stderr
    assert len(remote.stderr.strip().splitlines()) == 1
