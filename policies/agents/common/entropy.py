"""Adaptive entropy regulation (home-assistant study, section 3.3, eqs. 15-17).

    HS_t = E_{s∼D}[ −Σ_a π_θ(a|s) log π_θ(a|s) ]                                      (15)
    L_t = E[min(r_t Â_t, clip(r_t, 1 − ς, 1 + ς) Â_t)] − β̂_t HS_t                       (16)
    β̂_t = clip(β̂_min, β̂_max · 1 / (1 + exp(χ (HS̄_t − HS_target))), β̂_max)              (17)

HS̄_t is an exponential moving average of HS_t. While the policy's entropy is
above the target the coefficient falls towards β̂_min (let the distribution
shrink as it converges); when it drops below, the coefficient rises towards
β̂_max to keep exploring.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


def entropy_coefficient(smoothed_entropy: float, target: float, sensitivity: float, low: float, high: float) -> float:
    """Eq. (17)."""
    x = sensitivity * (smoothed_entropy - target)
    sigmoid = 1.0 / (1.0 + math.exp(x)) if x < 700 else 0.0
    return min(max(high * sigmoid, low), high)


@dataclass
class EntropySchedule:
    """target: HS_target. sensitivity: χ. low, high: β̂_min, β̂_max. smoothing: weight of the newest HS_t
    in the moving average."""

    target: float
    sensitivity: float = 5.0
    low: float = 1e-4
    high: float = 0.05
    smoothing: float = 0.3
    smoothed: float | None = None

    def update(self, entropy: float) -> float:
        """Takes HS_t of the latest rollout (eq. 15) and returns β̂_t."""
        if self.smoothed is None:
            self.smoothed = entropy
        else:
            self.smoothed = (1 - self.smoothing) * self.smoothed + self.smoothing * entropy
        return entropy_coefficient(self.smoothed, self.target, self.sensitivity, self.low, self.high)


def default_target(action_space) -> float:
    """Half the largest entropy of a discrete action space; for torques in [−1, 1] that of a Gaussian with
    standard deviation 0.3 per dimension."""
    import gymnasium
    import numpy as np

    if isinstance(action_space, gymnasium.spaces.Discrete):
        return 0.5 * math.log(action_space.n)
    if isinstance(action_space, gymnasium.spaces.MultiDiscrete):
        return 0.5 * float(np.sum(np.log(action_space.nvec)))
    return float(np.prod(action_space.shape)) * (0.5 * math.log(2 * math.pi * math.e) + math.log(0.3))
