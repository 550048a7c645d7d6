"""A particle filter over a person's discrete intent (home-assistant study, section 3.2).

Each particle is one intent hypothesis I^(j) with a weight w^(j). A step is the
recursive Bayes update of eq. (6) by sampling:

    predict   I_t^(j) ~ P(I_t | I_{t-1}^(j))              (the transition model)
    weight    w_t^(j) ∝ w_{t-1}^(j) · P(O_t | I_t^(j))    (the observation likelihood)

and the belief is eq. (5), P(I_t = k | H_t) ≈ Σ_j w_t^(j) δ(k − I_t^(j)).
The consistency index of eq. (14) is CO_t = 1 / (M Σ_j ŵ_t^(j)²), the
effective sample size over M. When ESS = M · CO_t falls below β·M the
particles are resampled (systematic resampling) and, as the study
prescribes, their number M adapts between `min_particles` and
`max_particles`: degenerate weights ask for more particles, a run of very
consistent steps lets the filter shed some. Resampling keeps the
high-weight particles and adds new ones (a fraction `rejuvenation` drawn
uniformly over the intents), so that no hypothesis dies out for good.
"""

from __future__ import annotations

import numpy as np


def effective_sample_size(weights: np.ndarray) -> float:
    """ESS = 1 / Σ ŵ² of normalised weights."""
    return float(1.0 / np.sum(np.square(weights)))


def consistency_index(weights: np.ndarray) -> float:
    """Eq. (14): CO_t = 1 / (M Σ ŵ²), 1 for equal weights, 1/M when one particle has them all."""
    return effective_sample_size(weights) / len(weights)


def systematic_resample(weights: np.ndarray, count: int, rng: np.random.Generator) -> np.ndarray:
    """Indices of `count` particles drawn in proportion to `weights` with one uniform offset."""
    positions = (rng.random() + np.arange(count)) / count
    cumulative = np.cumsum(weights)
    cumulative[-1] = 1.0  # guard against rounding
    return np.searchsorted(cumulative, positions, side="right").clip(max=len(weights) - 1)


class ParticleFilter:
    """transition: K x K row-stochastic matrix P(I_t = j | I_{t-1} = i), per update.
    particles: M at the start (the study's default 128), kept within [min_particles, max_particles] (50-200).
    beta: resample when ESS < beta·M (the study: 0.4-0.6). rejuvenation: share of the resampled particles
    drawn anew, uniformly over the intents. seed: the filter's own random stream.
    """

    def __init__(self, transition, particles: int = 128, min_particles: int = 50, max_particles: int = 200,
                 beta: float = 0.5, rejuvenation: float = 0.05, seed: int = 0) -> None:
        self.transition = np.asarray(transition, dtype=np.float64)
        k = self.transition.shape[0]
        if self.transition.shape != (k, k) or not np.allclose(self.transition.sum(axis=1), 1.0):
            raise ValueError("the transition matrix must be square with rows summing to 1")
        if not (0 < min_particles <= particles <= max_particles):
            raise ValueError("need 0 < min_particles <= particles <= max_particles")
        if not 0.0 < beta < 1.0:
            raise ValueError("beta must be within (0, 1)")
        if not 0.0 <= rejuvenation < 1.0:
            raise ValueError("rejuvenation must be within [0, 1)")
        self.rejuvenation = rejuvenation
        self.intents = k
        self.initial, self.min_particles, self.max_particles, self.beta = particles, min_particles, max_particles, beta
        self._cumulative = np.cumsum(self.transition, axis=1)
        self._cumulative[:, -1] = 1.0
        self.reset(seed)

    def reset(self, seed: int) -> None:
        """Particles spread evenly over the intents with equal weights (the study's initial state)."""
        self.rng = np.random.default_rng(seed)
        self.particles = np.arange(self.initial) % self.intents
        self.weights = np.full(self.initial, 1.0 / self.initial)
        self.resampled = 0
        self._steady = 0
        self._consistency = 1.0

    @property
    def size(self) -> int:
        return len(self.particles)

    def update(self, likelihood) -> None:
        """One step of eq. (6). likelihood: P(O_t | I = k) for each intent k, up to a constant."""
        likelihood = np.asarray(likelihood, dtype=np.float64)
        u = self.rng.random(self.size)
        self.particles = (u[:, None] >= self._cumulative[self.particles]).sum(axis=1).clip(max=self.intents - 1)
        weights = self.weights * likelihood[self.particles]
        total = weights.sum()
        if not np.isfinite(total) or total <= 0.0:  # the observation ruled out every hypothesis: start afresh
            weights = np.ones(self.size)
            total = float(self.size)
        self.weights = weights / total
        self._consistency = consistency_index(self.weights)  # before any resampling evens the weights
        self._adapt()

    def _adapt(self) -> None:
        ess = self._consistency * self.size
        if ess < self.beta * self.size:
            # Degenerate: resample, with more particles to explore the hypotheses again.
            count = min(self.max_particles, int(np.ceil(self.size * 1.25)))
            self._resample(count)
            self._steady = 0
        elif ess > 0.95 * self.size:
            self._steady += 1
            if self._steady >= 20 and self.size > self.min_particles:
                # Long consistent: fewer particles carry the same belief.
                self._resample(max(self.min_particles, int(self.size * 0.9)))
                self._steady = 0
        else:
            self._steady = 0

    def _resample(self, count: int) -> None:
        chosen = systematic_resample(self.weights, count, self.rng)
        self.particles = self.particles[chosen]
        fresh = self.rng.random(count) < self.rejuvenation
        self.particles[fresh] = self.rng.integers(0, self.intents, int(fresh.sum()))
        self.weights = np.full(count, 1.0 / count)
        self.resampled += 1

    def belief(self) -> np.ndarray:
        """Eq. (5): P(I_t = k | H_t) for each k."""
        return np.bincount(self.particles, weights=self.weights, minlength=self.intents)

    def consistency(self) -> float:
        """Eq. (14), of the last update's weights."""
        return self._consistency
