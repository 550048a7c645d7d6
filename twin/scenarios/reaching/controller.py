"""Reaching: the policy decides the four joint torques directly; a learner's action is the torques scaled
to [-1, 1] of each driver's limit."""

from __future__ import annotations

import gymnasium
import numpy as np

import robots
from twin.can.joints import TORQUE
from twin.policy.controller import Controller, decision_numbers
from twin.policy.core import Observation
from twin.robots.arm import CAN_JOINTS, TORQUE_LIMITS
from twin.scenarios.reaching import observation

LIMITS = np.asarray(TORQUE_LIMITS, dtype=np.float64)


class ReachingController(Controller):
    dbc = robots.path("arm.dbc")
    joints = CAN_JOINTS
    messages = TORQUE

    def __init__(self, config) -> None:
        super().__init__(config)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (observation.SIZE,), np.float64)
        self.decision_space = gymnasium.spaces.Box(-LIMITS, LIMITS, dtype=np.float64)
        self.action_space = gymnasium.spaces.Box(-1.0, 1.0, (len(LIMITS),), np.float32)
        self.torque = np.zeros(len(self.joints))

    def observe(self, tick, inputs, positions, velocities) -> Observation:
        return Observation(tick, observation.observe(inputs), positions, velocities)

    def decide(self, decision) -> None:
        self.torque = np.asarray(decision, dtype=float)

    def command(self, tick, obs):
        return list(self.torque), {"torque": [float(t) for t in self.torque]}

    def idle_outputs(self):
        return {"torque": [0.0] * len(self.joints)}

    def from_action(self, action):
        return np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0) * LIMITS

    def to_action(self, decision):
        return (np.asarray(decision, dtype=np.float64) / LIMITS).clip(-1.0, 1.0).astype(np.float32)

    @property
    def safe_action(self):
        return np.zeros(len(LIMITS), dtype=np.float32)

    def external_description(self):
        return {"torque_limits": list(TORQUE_LIMITS)}

    def external_decision_schema(self):
        return {"type": "object", "required": ["torque"], "properties": {"torque": {
            "type": "array", "minItems": len(LIMITS), "maxItems": len(LIMITS),
            "prefixItems": [{"type": "number", "minimum": -limit, "maximum": limit} for limit in TORQUE_LIMITS],
            "description": f"N.m for {', '.join(self.joints)}, within the drivers' limits"}}}

    def external_outputs(self, decision):
        return {"torque": np.asarray(decision, dtype=np.float64).tolist()}

    def external_decision(self, outputs):
        return np.asarray(decision_numbers(outputs, "torque", TORQUE_LIMITS))
