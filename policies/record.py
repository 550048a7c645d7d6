"""`twin record hallway`: demonstrations as a Minari dataset, for learning from demonstration.

The robot is driven as in the hallway study: the demonstrator (the
researcher, who sees what the people are doing) picks the sounds, the
baseline's navigation picks the motions. Every control step is one
(observation, action) pair of twin/Hallway-v0, stored in Farama's Minari
format (HDF5; docs/datasets.md) in the folder the user names. Infos hold
the ground truth of each step.
"""

from __future__ import annotations

import contextlib
import os
import warnings
from pathlib import Path

import numpy as np
from tqdm import tqdm

from policies.scripted.hallway import HallwayBaseline
from twin import config as configuration
from twin.errors import TwinError
from twin.scenarios.hallway.demonstrator import Demonstrator
from twin.scenarios.hallway.env import HallwayEnv
from twin.scenarios.hallway.scenario import HallwayScenario

DATASET_ID = "twin/hallway-demonstrator-v0"


@contextlib.contextmanager
def datasets_at(folder: Path):
    """Minari finds its datasets through MINARI_DATASETS_PATH; point it at `folder` while recording only."""
    before = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(folder)
    try:
        yield
    finally:
        if before is None:
            os.environ.pop("MINARI_DATASETS_PATH", None)
        else:
            os.environ["MINARI_DATASETS_PATH"] = before


def record(episodes: int, out: Path, seed: int = 0, steps: int | None = None, pedestrians: int | None = None,
           config_path: str | None = None, progress: bool | None = None) -> Path:
    """Records `episodes` demonstrated episodes under `out`; returns the dataset's folder."""
    import minari

    out = Path(out).resolve()
    if (out / DATASET_ID).exists():
        raise TwinError(f"{out / DATASET_ID} already exists; choose another --out or remove it")
    config = HallwayScenario.configure(config_path, steps=steps, pedestrians=pedestrians)
    env = HallwayEnv(config=configuration.replace(config, seed=seed))
    buffers = []
    try:
        for episode in tqdm(range(episodes), desc="recording", unit="episode",
                            disable=not progress if progress is not None else None):
            buffers.append(_episode(env, seed + episode, Demonstrator(config.control_step),
                                    HallwayBaseline(config), episode))
        with datasets_at(out), warnings.catch_warnings():  # minari asks for a code permalink and an email
            warnings.simplefilter("ignore", UserWarning)
            minari.create_dataset_from_buffers(
                dataset_id=DATASET_ID, buffer=buffers, env=env, action_space=env.action_space,
                observation_space=env.observation_space,
                algorithm_name="hallway demonstrator (the study's researcher's sound choice)", author="twin",
                description="Sounds a researcher would choose for a robot meeting people in a hospital hallway, with "
                            "the robot's BODY_25 keypoints, LiDAR blocked path and odometry; "
                            "one step per control step.")
    finally:
        env.close()
    return out / DATASET_ID


def _episode(env: HallwayEnv, seed: int, demonstrator: Demonstrator, navigator: HallwayBaseline, index: int):
    """One episode as a Minari episode buffer (observations and infos: steps + 1; the rest: steps)."""
    from minari.data_collector.episode_buffer import EpisodeBuffer

    observation, info = env.reset(seed=seed)
    observations, infos = [observation], [info]
    actions, rewards, terminations, truncations = [], [], [], []
    done = False
    while not done:
        outputs = env.master.outputs
        sound = demonstrator.label(outputs["user"], outputs["world"])
        motion = navigator.act(env.last_observation)["motion"]
        action = env.controller.to_action({"sound": sound, "motion": motion})
        observation, reward, terminated, truncated, info = env.step(action)
        observations.append(observation)
        infos.append(info)
        actions.append(action)
        rewards.append(reward)
        terminations.append(terminated)
        truncations.append(truncated)
        done = terminated or truncated

    def stack(items):
        return {key: np.stack([np.asarray(item[key]) for item in items]) for key in items[0]}

    return EpisodeBuffer(id=index, seed=seed, observations=stack(observations), actions=np.stack(actions),
                         rewards=rewards, terminations=terminations, truncations=truncations, infos=stack(infos))
