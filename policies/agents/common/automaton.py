"""The counterexample-guided automaton of section 3.4: failures of the policy, collected by the rules of
Table 1, clustered into automaton states; transitions weighted by action frequency and failure; the
automaton masks the transitions that fail and shapes the reward with their failure rate.

Collection (Table 1). A decision is a counterexample when what follows it shows one of the trigger
signals: an explicit task interruption (Task.deviation's Δact: at home, idle feedback on a pending
request or the person's load jumping), a user emotional fluctuation (the person's smoothed emotional
positivity, Task.emotion, falling by more than `fluctuation` over the decision), or behavioural stagnation
(`stagnation` decisions in a row starting the same action with nothing gained; letting a running action
run on, Task.lets_run_on, starts none). Judged on the smoothed positivity and on jumps of the load, the
scripted home robot's decisions are counterexamples far less often than on the raw tick-to-tick falls of
the noisy speech and face channels and on every rise of the load, which made 68–83 % of them failures.
Samples live in a sliding window of the last `window` decisions (older are "too old", Table 1's 1000
steps). Invalid samples are removed as the study says: a multimodal confidence
(Task.confidence: the share of the person's modalities present) below 0.2 or a modality-missing ratio
above 50 % (so below 0.5 in all); (state, action) cells with fewer than `min_support` observations are
too sparse to judge; a state whose action distribution is within KL 0.02 of the window's mean is "not an
actual fault" and masks nothing.

Structure. The states are the window's states clustered (k-means on unit vectors, cosine distance) into
`states` centres; then merged while two satisfy all three of the study's conditions: cosine distance below
`epsilon`, total-variation distance of their outbound transition distributions below `rho` (the two
taken as one target: a transition to either is to the merged state), Jaccard
overlap of their action sets above `eta` (with n_i + n_j >= min_support); a merge takes the
support-weighted centre (n_i s_i + n_j s_j)/(n_i + n_j) and transition distribution
(n_i P_i + n_j P_j)/(n_i + n_j). Each (state q, action a) cell counts its transitions and its failures;
P(fail | q, a) is their ratio.

Use. mask(state): the actions a with P(fail | q, a) >= `fail_threshold` and above the state's own failure
rate (on enough support, in a state that is a fault) are illegal: a learner starts out failing often, and
what the automaton forbids is what fails more than the rest does there. At least one action always stays
allowed. shaping(state, action):
-`shaping` * P(fail | q, a), added to the reward in training (the failure paths reverse-engineer it).
rebuild(): the structure from the window; training alternates it with the policy's updates (every
`twin train --automaton-every` updates, frozen for the last fifth of the run: "after the strategy is
stable, the automaton structure is frozen").
"""

from __future__ import annotations

import collections
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

MIN_CONFIDENCE = 0.5  # Table 1: below 0.20 (or a modality-missing ratio above 50 %) a sample is removed
NOT_A_FAULT_KL = 0.02


@dataclass
class Sample:
    """One decision: the agent's state then, the action (index), the state after, and whether it failed."""

    state: np.ndarray
    action: int
    next_state: np.ndarray
    failure: bool
    confidence: float


def _unit(x: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(x, axis=-1, keepdims=True)
    return x / np.where(norm > 0, norm, 1.0)


class CounterexampleAutomaton:
    """n_actions: the decisions' count (Discrete n). The rest: see the module's docstring."""

    def __init__(self, n_actions: int, states: int = 8, window: int = 1000, min_support: int = 5,
                 fail_threshold: float = 0.5, shaping: float = 1.0, fluctuation: float = 0.2, stagnation: int = 5,
                 epsilon: float = 0.05, rho: float = 0.2, eta: float = 0.5, seed: int = 0) -> None:
        self.n_actions, self.k, self.window = n_actions, states, window
        self.min_support, self.fail_threshold, self.shaping_weight = min_support, fail_threshold, shaping
        self.fluctuation, self.stagnation = fluctuation, stagnation
        self.epsilon, self.rho, self.eta, self.seed = epsilon, rho, eta, seed
        self.samples: collections.deque[Sample] = collections.deque(maxlen=window)
        self.centres = np.zeros((0, 0))
        self.counts = np.zeros((0, n_actions))  # decisions per (q, a)
        self.failures = np.zeros((0, n_actions))
        self.faulty = np.zeros(0, dtype=bool)  # states whose failures are actual faults (KL rule)
        self.rebuilds = 0
        self.frozen = False

    # ------------------------------------------------------------------ collection

    def is_failure(self, fluctuation: float, interrupted: bool, reward: float, repeats: int) -> bool:
        """Table 1's triggers for one decision: fluctuation, how far the person's emotional positivity fell
        over it (Task.emotion; the largest tick-to-tick fall of Δspeech, Δface where a scenario has none);
        interrupted, an explicit interruption during it (Task.deviation's Δact); repeats, how many decisions
        in a row started this action with nothing gained (reward <= 0)."""
        if interrupted or fluctuation > self.fluctuation:
            return True
        return reward <= 0 and repeats >= self.stagnation

    def record(self, sample: Sample) -> None:
        if sample.confidence >= MIN_CONFIDENCE:  # invalid samples are removed on the way in
            self.samples.append(sample)

    # ------------------------------------------------------------------ structure

    def rebuild(self) -> None:
        """Clusters the window's samples into states, merges them, counts the transitions and failures."""
        if self.frozen or len(self.samples) < self.min_support:
            return
        states = np.stack([s.state for s in self.samples])
        centres = self._kmeans(_unit(states), min(self.k, len(states)))
        assign = self._assign(centres, states)
        after = self._assign(centres, np.stack([s.next_state for s in self.samples]))
        actions = np.array([s.action for s in self.samples])
        failed = np.array([s.failure for s in self.samples], dtype=float)
        centres, assign, after = self._merge(centres, assign, after, actions)
        k = len(centres)
        self.counts, self.failures = np.zeros((k, self.n_actions)), np.zeros((k, self.n_actions))
        np.add.at(self.counts, (assign, actions), 1.0)
        np.add.at(self.failures, (assign, actions), failed)
        mean = self.counts.sum(0) / self.counts.sum()
        self.faulty = np.array([_kl(row / row.sum(), mean) >= NOT_A_FAULT_KL if row.sum() else False
                                for row in self.counts])
        self.centres = centres
        self.rebuilds += 1

    def _kmeans(self, x: np.ndarray, k: int, iterations: int = 20) -> np.ndarray:
        rng = np.random.default_rng(self.seed)
        centres = x[rng.choice(len(x), size=k, replace=False)]
        for _ in range(iterations):
            labels = np.argmax(x @ centres.T, axis=1)  # nearest by cosine
            for j in range(k):
                if np.any(labels == j):
                    centres[j] = x[labels == j].mean(axis=0)
            centres = _unit(centres)
        return centres

    @staticmethod
    def _assign(centres: np.ndarray, states: np.ndarray) -> np.ndarray:
        return np.argmax(_unit(states) @ centres.T, axis=1)

    def _merge(self, centres, assign, after, actions):
        """Merges pairs of states meeting the study's three conditions, until none does."""
        while len(centres) > 1:
            k = len(centres)
            support = np.bincount(assign, minlength=k).astype(float)
            outbound = np.zeros((k, k))
            np.add.at(outbound, (assign, after), 1.0)
            outbound /= np.maximum(outbound.sum(1, keepdims=True), 1.0)
            acted = [set(actions[assign == q]) for q in range(k)]
            pair = next(((i, j) for i in range(k) for j in range(i + 1, k)
                         if self.mergeable(centres[i], centres[j], *_as_one(outbound[i], outbound[j], i, j),
                                           acted[i], acted[j], support[i], support[j])), None)
            if pair is None:
                break
            i, j = pair
            merged = _unit((support[i] * centres[i] + support[j] * centres[j]) / (support[i] + support[j]))
            centres = np.delete(centres, j, axis=0)
            centres[i] = merged
            assign = np.where(assign == j, i, assign)
            after = np.where(after == j, i, after)
            assign, after = np.where(assign > j, assign - 1, assign), np.where(after > j, after - 1, after)
        return centres, assign, after

    def mergeable(self, s_i, s_j, p_i, p_j, a_i: set, a_j: set, n_i: float, n_j: float) -> bool:
        """The study's merge criterion: d_cos(s_i, s_j) < ε, TV(P_i, P_j) < ρ, |A_i ∩ A_j|/|A_i ∪ A_j| > η and
        n_i + n_j >= support_min."""
        cosine_distance = 1.0 - float(np.dot(_unit(s_i), _unit(s_j)))
        tv = 0.5 * float(np.abs(p_i - p_j).sum())
        jaccard = len(a_i & a_j) / len(a_i | a_j) if a_i | a_j else 1.0
        return cosine_distance < self.epsilon and tv < self.rho and jaccard > self.eta and \
            n_i + n_j >= self.min_support

    # ------------------------------------------------------------------ use

    def state_of(self, state: np.ndarray) -> int | None:
        return int(self._assign(self.centres, state[None])[0]) if len(self.centres) else None

    def failure_rate(self, state: np.ndarray) -> np.ndarray:
        """P(fail | q, a) for every a in the state's automaton state (0 where unknown or too sparse)."""
        q = self.state_of(state)
        if q is None:
            return np.zeros(self.n_actions)
        counts, failures = self.counts[q], self.failures[q]
        rate = np.divide(failures, counts, out=np.zeros(self.n_actions), where=counts > 0)
        return np.where(counts >= self.min_support, rate, 0.0)

    def mask(self, state: np.ndarray) -> np.ndarray:
        """1 allowed, 0 an illegal transition; at least one action stays allowed."""
        q = self.state_of(state)
        mask = np.ones(self.n_actions, np.float32)
        if q is None or not self.faulty[q]:
            return mask
        rate = self.failure_rate(state)
        typical = self.failures[q].sum() / max(self.counts[q].sum(), 1.0)
        mask[(rate >= self.fail_threshold) & (rate > typical)] = 0.0
        if not mask.any():
            mask[int(np.argmin(rate))] = 1.0
        return mask

    def shaping(self, state: np.ndarray, action: int) -> float:
        """The reward's shaping term: -shaping · P(fail | q, a)."""
        return -self.shaping_weight * float(self.failure_rate(state)[action])

    # ------------------------------------------------------------------ files

    def save(self, path: Path) -> None:
        data = {"n_actions": self.n_actions, "centres": self.centres.tolist(), "counts": self.counts.tolist(),
                "failures": self.failures.tolist(), "faulty": self.faulty.tolist(), "rebuilds": self.rebuilds,
                "settings": {"states": self.k, "window": self.window, "min_support": self.min_support,
                             "fail_threshold": self.fail_threshold, "shaping": self.shaping_weight,
                             "fluctuation": self.fluctuation, "stagnation": self.stagnation,
                             "epsilon": self.epsilon, "rho": self.rho, "eta": self.eta, "seed": self.seed}}
        Path(path).write_text(json.dumps(data) + "\n")

    @classmethod
    def emptied(cls, path: Path) -> "CounterexampleAutomaton":
        """The automaton saved at `path` with its settings but no states yet: as it was at its run's start
        (it masks nothing, shapes nothing)."""
        data = json.loads(Path(path).read_text())
        return cls(data["n_actions"], **data["settings"])

    @classmethod
    def load(cls, path: Path) -> "CounterexampleAutomaton":
        data = json.loads(Path(path).read_text())
        automaton = cls(data["n_actions"], **data["settings"])
        # one saved before its first build (a run stopped in its first steps) has no states yet
        automaton.centres = np.array(data["centres"], dtype=float) if data["centres"] else np.zeros((0, 0))
        automaton.counts, automaton.failures = np.array(data["counts"]), np.array(data["failures"])
        automaton.faulty = np.array(data["faulty"], dtype=bool)
        automaton.rebuilds, automaton.frozen = data["rebuilds"], True
        return automaton


def _as_one(p_i: np.ndarray, p_j: np.ndarray, i: int, j: int) -> tuple[np.ndarray, np.ndarray]:
    """Two outbound distributions with states i and j taken as the one they would merge into: a state's
    transitions to itself and to its twin are the same transition once they are merged."""
    def combined(p: np.ndarray) -> np.ndarray:
        q = np.delete(p, j)
        q[i] += p[j]
        return q
    return combined(p_i), combined(p_j)


def _kl(p: np.ndarray, q: np.ndarray) -> float:
    p, q = np.clip(p, 1e-12, 1.0), np.clip(q, 1e-12, 1.0)
    return float(np.sum(p * np.log(p / q)))
