"""What a policy sees and does."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Observation:
    """One tick's view of the world from the policy's side.

    tick: control tick.
    vector: the scenario's observation (the study's 33 elements for reaching).
    joint_positions, joint_velocities: joint state as the encoders report it on the CAN bus.
    """

    tick: int
    vector: np.ndarray
    joint_positions: np.ndarray
    joint_velocities: np.ndarray


class Policy(ABC):
    """Maps observations to joint torques (N.m)."""

    def reset(self, seed: int) -> None:
        """Called once before the first observation of a run."""

    @abstractmethod
    def act(self, observation: Observation) -> np.ndarray:
        """Joint torques for this tick."""

    def close(self) -> None:
        """Releases what the policy holds."""
