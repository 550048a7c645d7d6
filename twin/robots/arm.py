"""The Reacher study's arm: 4 torque-controlled joints, two segments and a hand."""

from __future__ import annotations

import numpy as np

import robots
from twin.physics.pybullet import Physics
from twin.robots.core import Robot

JOINTS = ["shoulder_1", "shoulder_2", "elbow_1", "elbow_2"]
# Names of the joints' motor drivers in the CAN database.
CAN_JOINTS = ["Shoulder1", "Shoulder2", "Elbow1", "Elbow2"]
TORQUE_LIMITS = [12.0, 12.0, 8.0, 8.0]  # N.m, what the drivers deliver at most
HAND_RADIUS = 0.04  # m
# A bent arm with the hand above the shoulder: away from the straight-arm singularity.
REST_POSE = [0.0, 0.5, 0.0, -1.4]


class ReachingArm(Robot):
    """The arm, its shoulder at `shoulder` in the world."""

    def __init__(self, physics: Physics, shoulder=(0.0, 0.0, 1.0)) -> None:
        super().__init__(physics, robots.path("arm.urdf"), shoulder, JOINTS)
        self.shoulder = np.asarray(shoulder, dtype=float)

    def hand_position(self) -> np.ndarray:
        """World position of the hand's centre."""
        return np.asarray(self.link_state("hand")[0])

    def kinematics(self, hand: np.ndarray | None = None) -> list[float]:
        """The study's 29 arm observations in its order, world axes, relative to the
        shoulder, in m, m/s and rad/s: position of the upper arm and the forearm
        (2 x 3), their rotation quaternions x, y, z, w (2 x 4), velocities (2 x 3),
        angular velocities (2 x 3), then the hand position (3). hand: its world position
        (hand_position()), where the caller has it already."""
        segments = [self.link_state(s) for s in ("upper_arm", "forearm")]
        values: list[float] = []
        for field in range(4):
            for state in segments:
                values += list(np.asarray(state[0]) - self.shoulder) if field == 0 else list(state[field])
        return values + list((self.hand_position() if hand is None else hand) - self.shoulder)
