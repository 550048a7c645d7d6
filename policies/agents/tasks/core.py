"""What a learning agent needs to know of a scenario: its state, its actions, what is unsafe, what deviates.

A Task maps the policy service's observation vector (the same on every
placement, in training and in serving) to the agent's state, and the
agent's action to the controller's decision. Its hyperparameter defaults
are the studies'.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any, ClassVar

import gymnasium
import numpy as np


class Task(ABC):
    scenario: ClassVar[str]
    action_space: gymnasium.Space
    state_size: int
    # Hyperparameters per algorithm (Stable-Baselines3 names), the studies' defaults.
    defaults: ClassVar[dict[str, dict[str, Any]]]
    algorithms: ClassVar[tuple[str, ...]]

    def __init__(self, config) -> None:
        self.config = config

    @abstractmethod
    def state(self, vector: np.ndarray) -> np.ndarray:
        """The agent's state (float32, roughly unit scale) for an observation vector."""

    @abstractmethod
    def decision(self, action) -> Any:
        """The controller's decision for an agent action."""

    @abstractmethod
    def action_of(self, decision) -> Any:
        """The agent action for a controller decision (to clone a scripted policy)."""

    @property
    @abstractmethod
    def safe_action(self):
        """The action while no policy answers: zero torque, stop, wait."""

    def action_mask(self, vector: np.ndarray) -> np.ndarray | None:
        """1 for allowed, 0 for unsafe actions (per dimension, concatenated); None: nothing is masked."""
        return None

    def deviation(self, vector: np.ndarray, previous: np.ndarray | None) -> np.ndarray | None:
        """The raw behavioural deviation indicators [Δspeech, Δface, Δact] of eq. (7); None: none."""
        return None

    def safe(self, reward: float, info: dict) -> bool:
        """Whether a step of a demonstration counts as safe behaviour (no negative feedback)."""
        return reward >= 0.0

    @property
    def mask_size(self) -> int:
        space = self.action_space
        if isinstance(space, gymnasium.spaces.Discrete):
            return int(space.n)
        if isinstance(space, gymnasium.spaces.MultiDiscrete):
            return int(np.sum(space.nvec))
        return 0


def task_for(scenario: str, config=None) -> Task:
    """The Task of a scenario; config: its configuration (the scenario's defaults if None)."""
    from twin.errors import TwinError
    from twin.scenarios import scenario_class

    config = config or scenario_class(scenario).config_class()
    if scenario == "reaching":
        from policies.agents.tasks.reaching import ReachingTask

        return ReachingTask(config)
    if scenario == "hallway":
        from policies.agents.tasks.hallway import HallwayTask

        return HallwayTask(config)
    if scenario == "home":
        from policies.agents.tasks.home import HomeTask

        return HomeTask(config)
    raise TwinError(f"no learning task for scenario '{scenario}'")
