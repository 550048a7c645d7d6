"""What a policy sees and does."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any

import numpy as np

from twin.clock import Clock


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
    """Maps observations to decisions in its controller's decision space.

    A policy that exchanges messages with something else (a policy service) names them in exchanges (name ->
    JSON Schema) and, while `exchanged` is a list (a recording sets it), appends each one as (name, its JSON).
    """

    exchanges: dict[str, dict[str, Any]] = {}
    exchanged: list[tuple[str, bytes]] | None = None

    def reset(self, seed: int) -> None:
        """Called once before the first observation of a run."""

    def start(self, clock: Clock) -> None:
        """Called after reset, when the run starts (a policy in another program connects here)."""

    def observe(self, observation: Observation) -> None:
        """Called with every tick's observation, whether or not a decision is due (a belief
        over the person's intent follows every tick)."""

    @abstractmethod
    def act(self, observation: Observation) -> Any:
        """The decision for this observation."""

    def report(self) -> dict[str, Any]:
        """Figures of the run for the summary (e.g. a policy service's misses)."""
        return {}

    def close(self) -> None:
        """Releases what the policy holds."""
