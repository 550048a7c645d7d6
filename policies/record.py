"""`twin record hallway`: demonstrations as a Minari dataset, for learning from demonstration.

The robot is driven as in the hallway study: the demonstrator (the
researcher, who sees what the people are doing) picks the sounds, the
baseline's navigation picks the motions. Every control step is one
(observation, action) pair of twin/Hallway-v0, stored in Farama's Minari
format (HDF5; docs/datasets.md) in the folder the user names. Infos hold
the ground truth of each step, and `sound_label`: the demonstrator's sound
for that observation.

With `policy`, a learner drives instead and the demonstrator only labels:
DAgger's data aggregation (Ross, Gordon & Bagnell 2011, Algorithm 3.1), the
states a learner visits, with the sound the demonstrator would have played
in each. A learner that missed a sound's moment is then in states no
demonstration shows (silent, blocked for seconds); its labels there teach
what to do in them. The actions are what was played, the labels what the
demonstrator said; `policies.irl.dataset` learns from the labels.
"""

from __future__ import annotations

import contextlib
import os
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from tqdm import tqdm

from policies.scripted.hallway import HallwayBaseline
from twin import config as configuration
from twin.errors import TwinError
from twin.policy.core import Policy
from twin.policy.factory import PolicyRequest, make_policy, policy_kind
from twin.scenarios.hallway.demonstrator import Demonstrator
from twin.scenarios.hallway.env import HallwayEnv
from twin.scenarios.hallway.scenario import HallwayScenario

if TYPE_CHECKING:
    from minari.data_collector.episode_buffer import EpisodeBuffer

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
           config_path: str | None = None, progress: bool | None = None, policy: str | None = None,
           beta: float = 0.0) -> Path:
    """Records `episodes` episodes under `out`; returns the dataset's folder.

    policy: None, the demonstrator plays its sounds and the baseline moves (demonstrations); or a --policy
    value (what `twin run hallway --policy` takes: a trained agent's folder, scripted, random, ...), which
    drives while the demonstrator labels (DAgger). beta: with a policy, the chance that a step plays the
    demonstrator's sound instead of the policy's (DAgger's mixture pi_i = beta pi* + (1 - beta) pi_i-hat;
    0, the learner alone, is the variant Ross et al. found works best in practice).
    """
    import minari

    if not 0.0 <= beta <= 1.0:
        raise TwinError(f"--beta must be within [0, 1], got {beta}")
    if beta and policy is None:
        raise TwinError("--beta mixes the demonstrator into a --policy's steps; give the policy")
    if policy is not None and policy_kind(policy)[0] in ("external", "service"):
        raise TwinError(f"--policy {policy}: the recording steps its policy in this process (a trained agent's or a "
                        f"reward's folder, scripted, random)")
    out = Path(out).resolve()
    if (out / DATASET_ID).exists():
        raise TwinError(f"{out / DATASET_ID} already exists; choose another --out or remove it")
    config = HallwayScenario.configure(config_path, steps=steps, pedestrians=pedestrians)
    env = HallwayEnv(config=configuration.replace(config, seed=seed))
    learner = None if policy is None else make_policy(policy, PolicyRequest("hallway", config, env.controller))
    mix = np.random.default_rng(seed)
    buffers = []
    try:
        for episode in tqdm(range(episodes), desc="recording", unit="episode",
                            disable=not progress if progress is not None else None):
            buffers.append(_episode(env, seed + episode, Demonstrator.of(config),
                                    learner or HallwayBaseline(config), episode, learner is None,
                                    lambda: beta > 0 and mix.random() < beta))
        actor = ("hallway demonstrator (the study's researcher's sound choice)" if policy is None else
                 f"{policy}, labelled by the hallway demonstrator (DAgger, beta {beta:g})")
        with datasets_at(out), warnings.catch_warnings():  # minari asks for a code permalink and an email
            warnings.simplefilter("ignore", UserWarning)
            minari.create_dataset_from_buffers(
                dataset_id=DATASET_ID, buffer=buffers, env=env, action_space=env.action_space,
                observation_space=env.observation_space, algorithm_name=actor, author="twin",
                description="Sounds a researcher would choose for a robot meeting people in a hospital hallway, with "
                            "the robot's BODY_25 keypoints, LiDAR blocked path and odometry; "
                            "one step per control step.")
    finally:
        env.close()
        if learner is not None:
            learner.close()
    return out / DATASET_ID


def _episode(env: HallwayEnv, seed: int, demonstrator: Demonstrator, actor: Policy, index: int,
             demonstrated: bool, expert_step) -> EpisodeBuffer:
    """One episode as a Minari episode buffer (observations and infos: steps + 1; the rest: steps).

    actor: the policy that moves (and, unless `demonstrated`, chooses the sound); expert_step(): whether
    this step plays the demonstrator's sound all the same (DAgger's beta)."""
    from minari.data_collector.episode_buffer import EpisodeBuffer

    observation, info = env.reset(seed=seed)
    actor.reset(seed)
    observations, infos = [observation], [info]
    actions, rewards, terminations, truncations = [], [], [], []
    done = False
    while True:
        outputs = env.master.outputs
        label = demonstrator.label(outputs["user"], outputs["world"])
        info["sound_label"] = label  # of the observation it is the info of
        if done:
            break
        actor.observe(env.last_observation)
        decision = actor.act(env.last_observation)
        if demonstrated or expert_step():
            decision = {**decision, "sound": label}
        action = env.controller.to_action(decision)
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
