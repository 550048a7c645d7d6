"""The intent belief a policy carries: evidence -> learned likelihood -> particle filter; saved as one file."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import numpy as np
import torch

from policies.belief.filter import ParticleFilter
from policies.belief.likelihood import LikelihoodNet
from twin import scenarios
from twin.errors import TwinError
from twin.scenarios.task import Intents


def intents_for(scenario: str, config=None, target: str = "intent") -> Intents:
    """What the belief tracks in `scenario` run with `config` (its defaults if None): its Task's Intents."""
    task = scenarios.get(scenario).make_task(config)
    if target not in task.targets:
        raise TwinError(f"the {scenario} belief tracks {' or '.join(map(repr, task.targets))}, not '{target}'")
    return task.intents(target)


def estimate_transitions(sequences, intents: int, smoothing: float = 1.0) -> np.ndarray:
    """P(I_t = j | I_{t-1} = i) per tick from logged true-intent sequences, with `smoothing` pseudo-counts
    spread over each row (so an unseen transition stays possible)."""
    counts = np.zeros((intents, intents))
    for sequence in sequences:
        s = np.asarray(sequence, dtype=int)
        np.add.at(counts, (s[:-1], s[1:]), 1.0)
    counts += smoothing / intents
    return counts / counts.sum(axis=1, keepdims=True)


class IntentBelief:
    """intents: what is tracked and its evidence. net: P(O | I). transition: the intent chain per tick.

    filter_options: ParticleFilter's particles, min_particles, max_particles, beta.
    """

    def __init__(self, scenario: str, intents: Intents, net: LikelihoodNet, transition, target: str = "intent",
                 filter_options: dict[str, Any] | None = None, metrics: dict[str, Any] | None = None) -> None:
        self.scenario, self.intents, self.net, self.target = scenario, intents, net, target
        self.transition = np.asarray(transition, dtype=np.float64)
        self.filter_options = dict(filter_options or {})
        self.metrics = dict(metrics or {})
        self.filter = ParticleFilter(self.transition, **self.filter_options)
        self._flat = np.ones(len(intents.names))

    def copy(self) -> "IntentBelief":
        """The same model with evidence state and a particle filter of its own (one per twin served)."""
        return IntentBelief(self.scenario, copy.copy(self.intents), self.net, self.transition, self.target,
                            self.filter_options, self.metrics)

    @property
    def names(self) -> tuple[str, ...]:
        return self.intents.names

    def reset(self, seed: int) -> None:
        self.intents.reset()
        self.filter.reset(seed)

    def update(self, vector: np.ndarray) -> None:
        """One tick: the observation vector's evidence updates the belief."""
        self.update_with(self.intents.features(vector))

    def update_with(self, features: np.ndarray | None) -> None:
        """One tick with this evidence (None: none)."""
        self.filter.update(self._flat if features is None else self.net.likelihood(features))

    def probabilities(self) -> np.ndarray:
        return self.filter.belief()

    def consistency(self) -> float:
        return self.filter.consistency()

    def save(self, path: Path) -> None:
        torch.save({"scenario": self.scenario, "target": self.target, "names": list(self.names),
                    "features": self.intents.size, "hidden": self.net.layers[0].out_features,
                    "weights": self.net.state_dict(), "transition": self.transition.tolist(),
                    "filter": self.filter_options, "metrics": self.metrics}, Path(path))

    @classmethod
    def load(cls, path: Path, config=None) -> "IntentBelief":
        """config: the scenario configuration the belief will run with (its evidence may depend on it)."""
        try:
            saved = torch.load(Path(path), weights_only=True)
        except FileNotFoundError:
            raise TwinError(f"no belief model at {path}") from None
        except Exception as error:
            raise TwinError(f"{path} is not a belief model ({str(error).splitlines()[0]})") from None
        intents = intents_for(saved["scenario"], config, saved["target"])
        if list(intents.names) != saved["names"] or intents.size != saved["features"]:
            raise TwinError(f"{path} was fitted for other intents or evidence than this version of twin uses")
        net = LikelihoodNet(saved["features"], len(saved["names"]), saved["hidden"])
        net.load_state_dict(saved["weights"])
        net.eval()
        return cls(saved["scenario"], intents, net, saved["transition"], saved["target"], saved["filter"],
                   saved["metrics"])
