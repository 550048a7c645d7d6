"""The cloned sound choice in the twin: `twin bc`'s random forest (policies.irl.cloning) fitted on the
whole dataset chooses the sound from the step's study features while the scripted baseline moves the
robot, as the DQN on the IRL reward does (policies.agents.dqn.sound): the hallway study's baseline
learner, closed loop. The folder it writes:

    agent.json    AgentInfo with algo "bc" (so `twin run hallway --policy DIR` and `twin eval DIR` take it)
    config.toml   the hallway configuration it plays in
    forest.pkl    the fitted forest (scikit-learn's, pickled: load only folders you made)
"""

from __future__ import annotations

import pickle
import time
from pathlib import Path

import numpy as np

from policies.agents.info import AgentInfo
from policies.irl import dataset
from policies.irl.cloning import ClonedSounds
from policies.irl.folds import copies, oversample
from policies.irl.reward import features_of
from policies.scripted.hallway import HallwayBaseline
from twin import config as configuration
from twin import scenarios
from twin.errors import TwinError
from twin.policy.core import Observation, Policy

SCENARIO, FOREST = "hallway", "forest.pkl"


def fit(dataset_path: Path, out: Path, trees: int = 50, seed: int = 0, oversampled: bool = True,
        config: str | None = None) -> Path:
    """Fits the forest on the whole dataset at `dataset_path` (its study features and held sounds; randomly
    oversampled unless `oversampled` is False) and writes the agent's folder `out`."""
    demos = dataset.load(Path(dataset_path))
    started = time.monotonic()
    weights = copies(oversample(demos.y, seed), len(demos.y)) if oversampled else None
    forest = ClonedSounds(trees, seed).fit(demos.X, demos.y, weights)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / FOREST).write_bytes(pickle.dumps({"forest": forest.model, "features": tuple(demos.features)}))
    cls = scenarios.get(SCENARIO)
    hallway_config = cls.configure(config) if config else cls.config_class()
    (out / "config.toml").write_text(configuration.dump(hallway_config, cls.name, cls.title))
    AgentInfo(scenario=SCENARIO, algo="bc", intent=False, seed=seed, target_steps=len(demos.y), steps=len(demos.y),
              wall_time_s=round(time.monotonic() - started, 1),
              hyperparameters={"trees": trees, "oversampled": oversampled, "dataset": str(dataset_path),
                               "action": "sound from the forest; motion from the scripted baseline"}).save(out)
    return out


class BcSoundPolicy(Policy):
    """The cloned forest's sound, the scripted baseline's motion."""

    def __init__(self, folder: Path, config) -> None:
        try:
            saved = pickle.loads((Path(folder) / FOREST).read_bytes())
        except (OSError, pickle.UnpicklingError, EOFError) as error:
            raise TwinError(f"{folder}: no cloned forest to load ({error})") from None
        self.forest, self.features = saved["forest"], saved["features"]
        self.baseline = HallwayBaseline(config)

    def reset(self, seed: int) -> None:
        self.baseline.reset(seed)

    def act(self, observation: Observation):
        x = features_of(observation.vector, self.features)[None]
        sound = int(self.forest.classes_[np.argmax(self.forest.predict_proba(x)[0])])
        return {"sound": sound, "motion": self.baseline.act(observation)["motion"]}
