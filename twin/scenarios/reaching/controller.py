"""Reaching: the policy decides the four joint torques directly; a learner's action is the torques scaled
to [-1, 1] of each driver's limit."""

from __future__ import annotations

import gymnasium
import numpy as np

import robots
from twin.can.joints import TORQUE
from twin.errors import TwinError
from twin.policy.controller import Controller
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

    def external_decision(self, outputs):
        try:
            torque = np.asarray(outputs["torque"], dtype=float)
        except (KeyError, TypeError, ValueError):
            raise TwinError(f"the external policy's outputs need 'torque': "
                            f"a list of {len(self.joints)} numbers") from None
        if torque.shape != (len(self.joints),) or not np.all(np.isfinite(torque)):
            raise TwinError(f"the external policy sent torque {outputs['torque']!r}; "
                            f"expected {len(self.joints)} finite numbers")
        if np.any(np.abs(torque) > LIMITS):
            raise TwinError(f"the external policy sent torque {outputs['torque']!r}, beyond the drivers' limits "
                            f"{list(TORQUE_LIMITS)} N.m")
        return torque
