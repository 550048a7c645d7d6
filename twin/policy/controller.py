"""The robot-side half of every policy: what a scenario's controller provides to the policy participant."""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

from twin.can.joints import JointMessages
from twin.participant import Values
from twin.policy.core import Observation


class Controller(ABC):
    """The robot-side half of a policy. config: the scenario's configuration.

    dbc: the robot's CAN database. joints: its motor drivers, in command order.
    messages: the names of their command and state messages.
    observation_space: what the policy sees (the scenario's observation vector).
    decision_space: what a policy decides (torques in N.m, a sound and a motion, an action index).
    action_space: what a learner acts in (torques scaled to [-1, 1], ...); from_action turns its action
    into a decision, to_action a decision back into its action (to clone a scripted policy).
    """

    dbc: Path
    joints: list[str]
    messages: JointMessages
    observation_space: gymnasium.Space
    decision_space: gymnasium.Space
    action_space: gymnasium.Space

    def __init__(self, config) -> None:
        self.config = config

    def reset(self, seed: int) -> None:
        """Called before the first tick of a run."""

    @abstractmethod
    def observe(self, tick: int, inputs: Values, positions: np.ndarray, velocities: np.ndarray) -> Observation:
        """The policy's observation for this tick."""

    def needs_decision(self) -> bool:
        """Whether the policy decides this tick (a controller running a long action may not need one)."""
        return True

    @abstractmethod
    def decide(self, decision: Any) -> None:
        """Takes the policy's decision."""

    @abstractmethod
    def command(self, tick: int, observation: Observation) -> tuple[list[float], Values]:
        """Setpoints for the motor drivers and the participant's outputs for this tick."""

    @abstractmethod
    def idle_outputs(self) -> Values:
        """Outputs before the first decision (and after a missed one)."""

    @abstractmethod
    def from_action(self, action) -> Any:
        """The decision for a learner's action (an element of action_space)."""

    @abstractmethod
    def to_action(self, decision) -> Any:
        """The learner's action for a decision."""

    @property
    @abstractmethod
    def safe_action(self):
        """The learner's action while no policy answers: zero torque, stop, wait."""

    def external_description(self) -> dict[str, Any]:
        """What an external policy is told at init about the decisions it makes (names, limits)."""
        return {}

    def external_inputs(self, observation: Observation) -> Values:
        """What an external policy is sent for a decision."""
        return {"observation": [float(x) for x in np.ravel(observation.vector)],
                "joint_position": [float(x) for x in observation.joint_positions],
                "joint_velocity": [float(x) for x in observation.joint_velocities]}

    @abstractmethod
    def external_decision(self, outputs: Values) -> Any:
        """The decision in an external policy's outputs; raises TwinError when they are not one."""
