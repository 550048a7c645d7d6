"""`twin belief fit`: log FMU episodes, estimate the intent chain, fit the likelihood, judge on held-out runs.

Logs come from co-simulation runs with the scenario's scripted policy (cycling
through its Task's belief_conditions, e.g. reaching over a range of p_right,
so that every preference is seen): each
tick gives the evidence of the policy's observation and the FMU's true
intent. The transition model is counted from the true-intent sequences; the
likelihood network is fitted by maximum likelihood; then held-out episodes
(other seeds) measure the accuracy of three guesses of the intent per tick:
the prior (the most frequent intent), the network alone (argmax q(I | O)),
and the belief (argmax of the particle filter).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from policies.belief.likelihood import fit as fit_likelihood
from policies.belief.model import IntentBelief, estimate_transitions, intents_for
from twin import scenarios
from twin.master import Observer
from twin.scenarios.run import RunOptions, configure, run_scenario


@dataclass
class Episode:
    vectors: np.ndarray  # ticks x observation size
    truth: np.ndarray  # ticks
    flags: dict[str, Any] = field(default_factory=dict)  # the run flags it was logged with


class _Logger(Observer):
    def __init__(self, intents) -> None:
        self.intents, self.vectors, self.truth = intents, [], []

    def on_tick(self, master, tick: int) -> None:
        self.vectors.append(np.array(master.participant("policy").observation.vector, dtype=np.float64))
        self.truth.append(self.intents.truth(master.outputs["user"]))


def record(scenario: str, seed: int, target: str = "intent", steps: int | None = None,
           flags: dict[str, Any] | None = None, config: str | None = None) -> Episode:
    """One episode of the scripted policy, logged tick by tick; flags: run flags (e.g. p_right); config: a
    configuration file (None: the scenario's defaults)."""
    options = RunOptions(scenario=scenario, config=config, seed=seed, steps=steps, **(flags or {}))
    _, configured = configure(options)
    logger = _Logger(intents_for(scenario, configured, target))
    run_scenario(options, quiet=True, observers=[logger])
    return Episode(np.array(logger.vectors), np.array(logger.truth, dtype=int), dict(flags or {}))


def _episodes(scenario: str, seeds, target: str, steps: int | None, label: str, config: str | None = None
              ) -> list[Episode]:
    conditions = scenarios.get(scenario).task.belief_conditions
    episodes = []
    for i, seed in enumerate(tqdm(list(seeds), desc=f"{label} episodes", unit="episode", leave=False)):
        episodes.append(record(scenario, seed, target, steps, conditions[i % len(conditions)], config))
    return episodes


def _features(scenario: str, episode: Episode, target: str) -> list[np.ndarray | None]:
    """Each tick's evidence (None: none that tick)."""
    intents = intents_for(scenario, None, target)  # the evidence does not depend on the configuration
    intents.reset()
    return [intents.features(v) for v in episode.vectors]


def held_out_episodes(scenario: str, target: str, held_out: int, seed: int = 0, steps: int | None = None,
                      config: str | None = None) -> list[Episode]:
    """The episodes fit_belief judges a belief on (seeds 10,000 on from its own)."""
    return _episodes(scenario, range(seed + 10_000, seed + 10_000 + held_out), target, steps, "held-out", config)


def believed(belief: IntentBelief, episodes: list[Episode], seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Every tick's true target and the belief's guess (its most probable), over `episodes`."""
    truth, guess = [], []
    for n, episode in enumerate(episodes):
        belief.reset(seed + n)
        for vector, true in zip(episode.vectors, episode.truth):
            belief.update_with(belief.intents.features(vector))
            truth.append(int(true))
            guess.append(int(np.argmax(belief.probabilities())))
    return np.array(truth, dtype=int), np.array(guess, dtype=int)


def evaluate(belief: IntentBelief, episodes: list[Episode], prior_guess: int, seed: int = 0) -> dict[str, Any]:
    """Per-tick accuracy of the prior, the network (the prior's guess on ticks without evidence) and the
    belief on `episodes`, and the belief's confusion matrix (rows: true intent, columns: believed)."""
    k = len(belief.names)
    confusion = np.zeros((k, k), dtype=int)
    hits = {"prior": 0, "network": 0, "belief": 0}
    ticks = 0
    for n, episode in enumerate(episodes):
        belief.reset(seed + n)
        for vector, truth in zip(episode.vectors, episode.truth):
            features = belief.intents.features(vector)
            guess = prior_guess if features is None else int(np.argmax(belief.net.posterior(features)))
            belief.update_with(features)
            believed = int(np.argmax(belief.probabilities()))
            confusion[truth, believed] += 1
            hits["belief"] += believed == truth
            hits["network"] += guess == truth
            hits["prior"] += prior_guess == truth
        ticks += len(episode.truth)
    return {"ticks": ticks, **{f"{name}_accuracy": float(count) / max(1, ticks) for name, count in hits.items()},
            "confusion": confusion.tolist()}


def fit_belief(scenario: str, target: str = "intent", episodes: int = 16, held_out: int = 4, seed: int = 0,
               steps: int | None = None, epochs: int = 100, filter_options: dict[str, Any] | None = None,
               config: str | None = None) -> IntentBelief:
    """Records, fits and evaluates a belief; its metrics (accuracies, confusion) travel with it. config: the
    configuration file its episodes run (None: the scenario's defaults); steps overrides its episode length."""
    train = _episodes(scenario, range(seed, seed + episodes), target, steps, "logging", config)
    test = held_out_episodes(scenario, target, held_out, seed, steps, config)
    pairs = [(f, t) for e in train for f, t in zip(_features(scenario, e, target), e.truth) if f is not None]
    x = np.array([f for f, _ in pairs])
    y = np.array([t for _, t in pairs], dtype=int)
    intents = intents_for(scenario, None, target)
    net, losses = fit_likelihood(x, y, len(intents.names), epochs=epochs, seed=seed)
    transition = estimate_transitions([e.truth for e in train], len(intents.names))
    belief = IntentBelief(scenario, intents, net, transition, target, filter_options)
    all_truth = np.concatenate([e.truth for e in train])
    prior_guess = int(np.bincount(all_truth, minlength=len(intents.names)).argmax())
    belief.metrics = {"train_ticks": int(len(all_truth)), "evidence_ticks": int(len(y)), "train_episodes": episodes,
                      "held_out_episodes": held_out,
                      "loss": losses, "prior_guess": intents.names[prior_guess],
                      **evaluate(belief, test, prior_guess, seed)}
    return belief


def plot_confusion(belief: IntentBelief, path: Path) -> None:
    """The held-out confusion matrix, row-normalised, as a PNG."""
    m = belief.metrics
    plot_matrix(m["confusion"], belief.names, f"{belief.scenario} {belief.target}: belief {m['belief_accuracy']:.2f}, "
                                              f"prior {m['prior_accuracy']:.2f}", path)


def plot_matrix(confusion, names, title: str, path: Path) -> None:
    """A confusion matrix (rows: true, columns: believed), row-normalised, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    confusion = np.array(confusion, dtype=float)
    rates = confusion / np.maximum(confusion.sum(axis=1, keepdims=True), 1)
    figure, axes = plt.subplots(figsize=(1.2 * len(names) + 2.5, 1.0 * len(names) + 2))
    image = axes.imshow(rates, cmap="Blues", vmin=0, vmax=1)
    for (i, j), rate in np.ndenumerate(rates):
        axes.text(j, i, f"{rate:.2f}", ha="center", va="center", color="white" if rate > 0.5 else "black")
    axes.set_xticks(range(len(names)), names, rotation=30, ha="right")
    axes.set_yticks(range(len(names)), names)
    axes.set_xlabel("believed")
    axes.set_ylabel("true")
    axes.set_title(title)
    figure.colorbar(image, ax=axes, fraction=0.046)
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
