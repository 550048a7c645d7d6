"""The robot-side half of every policy: what a scenario's controller provides to the policy participant."""

from __future__ import annotations

from abc import ABC, abstractmethod
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

from twin.can.joints import JointMessages
from twin.errors import TwinError
from twin.participant import Values
from twin.policy.core import Observation


def decision_index(outputs: Values, field: str, count: int) -> int:
    """outputs[field] as an index below `count`; a TwinError naming the field for anything else (a
    fraction, a string, a boolean is refused, not rounded: what the schema's integer allows, 3 or 3.0)."""
    value = outputs.get(field) if isinstance(outputs, dict) else None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not float(value).is_integer() \
            or not 0 <= value < count:
        raise TwinError(f"the external policy's outputs need '{field}': an index 0-{count - 1}, got {value!r}")
    return int(value)


def decision_numbers(outputs: Values, field: str, limits) -> list[float]:
    """outputs[field] as len(limits) finite numbers within ±limits; a TwinError naming the field otherwise."""
    value = outputs.get(field) if isinstance(outputs, dict) else None
    if not isinstance(value, list) or len(value) != len(limits) or not all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x) for x in value):
        raise TwinError(f"the external policy's outputs need '{field}': a list of {len(limits)} finite numbers, "
                        f"got {value!r}")
    if any(abs(x) > limit for x, limit in zip(value, limits)):
        raise TwinError(f"the external policy sent {field} {value!r}, beyond the limits {list(limits)}")
    return [float(x) for x in value]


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

    def external_inputs_schema(self) -> dict[str, Any]:
        """JSON Schema of external_inputs: what every step query to an external policy carries."""
        numbers = lambda n: {"type": "array", "items": {"type": "number"}, "minItems": n, "maxItems": n}  # noqa: E731
        size = int(np.prod(self.observation_space.shape or (1,)))
        return {"type": "object", "required": ["observation", "joint_position", "joint_velocity"],
                "properties": {"observation": {**numbers(size), "description": "the scenario's observation vector"},
                               "joint_position": {**numbers(len(self.joints)),
                                                  "description": f"encoder positions of {', '.join(self.joints)}, rad"},
                               "joint_velocity": {**numbers(len(self.joints)),
                                                  "description": "encoder velocities, rad/s"}}}

    def external_decision_schema(self) -> dict[str, Any]:
        """JSON Schema of the outputs external_decision accepts (the same ranges it checks). A scenario
        plug-in without one gets this: any object, checked by its external_decision alone."""
        return {"type": "object", "description": "the scenario's decision (its controller checks it)"}

    def external_outputs(self, decision: Any) -> Values:
        """A decision as an external policy would send it: what external_decision reads back (and the
        decision schema describes). A scenario plug-in without one gets the decision as JSON under "decision"."""
        value = decision.tolist() if isinstance(decision, np.ndarray) else decision
        return {"decision": value}

    @abstractmethod
    def external_decision(self, outputs: Values) -> Any:
        """The decision in an external policy's outputs; raises TwinError when they are not one."""
