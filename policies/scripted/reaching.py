"""Scripted reaching baseline: a task-space PD controller with gravity compensation.

To the target while one is shown; during the inter-stimulus interval back to
the centre of the four targets (the study's optimal resting position when
every target is equally likely). The controller uses its own model of the
arm (a second PyBullet world) for kinematics and gravity, fed with the joint
state the encoders report over CAN, as a real model-based controller would:

    tau = J(q)^T (Kp (x* - x) - Kd J(q) qdot) + g(q) - D qdot
"""

from __future__ import annotations

import numpy as np

from twin.physics.pybullet import Physics
from twin.policy.core import Observation, Policy
from twin.robots.arm import TORQUE_LIMITS, ReachingArm
from twin.scenarios.reaching import observation as o
from twin.scenarios.reaching.config import SHOULDER, SU

# The centre of the four targets: straight above the shoulder at the targets' height.
REST = np.array([0.0, 0.0, 9.0 * SU])


class ReachingPD(Policy):
    """config: the run's ReachingConfig. kp: task-space stiffness, N/m. kd: task-space damping, N.s/m.
    joint_damping: N.m.s/rad."""

    def __init__(self, config=None, kp: float = 120.0, kd: float = 10.0, joint_damping: float = 0.1) -> None:
        self.kp, self.kd, self.joint_damping = kp, kd, joint_damping
        self.model = Physics(timestep=0.01)
        self.arm = ReachingArm(self.model, SHOULDER)
        self.limits = np.asarray(TORQUE_LIMITS)
        self._hand = self.arm.links["hand"]

    def goal(self, observation: Observation) -> np.ndarray:
        """Where the hand should go, relative to the shoulder, m."""
        vector = observation.vector
        return vector[o.GOAL] if vector[o.PRESENT] > 0.5 else REST

    def act(self, observation: Observation) -> np.ndarray:
        q = [float(x) for x in observation.joint_positions]
        qd = [float(x) for x in observation.joint_velocities]
        zeros = [0.0] * len(q)
        client = self.model.client
        self.arm.reset(q)
        hand = self.arm.hand_position() - np.asarray(SHOULDER)
        jacobian = np.asarray(client.calculateJacobian(self.arm.body, self._hand, [0.0, 0.0, 0.0], q, zeros, zeros)[0])
        gravity = np.asarray(client.calculateInverseDynamics(self.arm.body, q, zeros, zeros))
        hand_velocity = jacobian @ np.asarray(qd)
        force = self.kp * (self.goal(observation) - hand) - self.kd * hand_velocity
        torque = jacobian.T @ force + gravity - self.joint_damping * np.asarray(qd)
        return np.clip(torque, -self.limits, self.limits)

    def close(self) -> None:
        self.model.close()
