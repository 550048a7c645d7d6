"""Reaching: the policy decides the four joint torques directly."""

from __future__ import annotations

import gymnasium
import numpy as np

import robots
from policies.controllers.core import Controller
from policies.core import Observation
from twin.can.joints import TORQUE
from twin.errors import TwinError
from twin.robots.arm import CAN_JOINTS, TORQUE_LIMITS
from twin.scenarios.reaching import observation


class ReachingController(Controller):
    dbc = robots.path("arm.dbc")
    joints = CAN_JOINTS
    messages = TORQUE

    def __init__(self) -> None:
        limits = np.asarray(TORQUE_LIMITS, dtype=np.float64)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (observation.SIZE,), np.float64)
        self.decision_space = gymnasium.spaces.Box(-limits, limits, dtype=np.float64)
        self.torque = np.zeros(len(self.joints))

    def observe(self, tick, inputs, positions, velocities) -> Observation:
        return Observation(tick, observation.observe(inputs), positions, velocities)

    def decide(self, decision) -> None:
        self.torque = np.asarray(decision, dtype=float)

    def command(self, tick, obs):
        return list(self.torque), {"torque": [float(t) for t in self.torque]}

    def idle_outputs(self):
        return {"torque": [0.0] * len(self.joints)}

    def external_description(self):
        return {"torque_limits": list(TORQUE_LIMITS)}

    def external_decision(self, outputs):
        try:
            torque = np.asarray(outputs["torque"], dtype=float)
        except (KeyError, TypeError, ValueError):
            raise TwinError(f"the external policy's outputs need 'torque': a list of {len(self.joints)} numbers") from None
        if torque.shape != (len(self.joints),) or not np.all(np.isfinite(torque)):
            raise TwinError(f"the external policy sent torque {outputs['torque']!r}; "
                            f"expected {len(self.joints)} finite numbers")
        return torque
