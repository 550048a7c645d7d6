"""`twin record hallway` saves (state, action) demonstrations as a Minari dataset."""

import numpy as np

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
    assert set(episode.infos) >= {"event", "actor_state", "tick"}
    again = run_twin("record", "hallway", "--episodes", "1", "--steps", "10", "--out", str(tmp_path))
    assert again.returncode == 1 and "already exists" in again.stderr
