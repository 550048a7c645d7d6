"""The world participant of the reaching task (its physics twin): the arm on its CAN motor drivers,
and the target to touch.

Inputs: target_x, target_y, target_z (su), target_present (from the person);
command_frames (how many torque frames the policy sent for this tick) and
safe_torque_off (the master applied the policy's safe action).
Outputs: arm (the 29 kinematic observations), hand_x, hand_y, hand_z (su),
touch, joint_frames (encoder frames sent for the new tick), torque (what the
drivers applied, N.m).
"""

from __future__ import annotations

from typing import Any

import numpy as np

import robots
from twin.can.joints import TORQUE
from twin.clock import Clock
from twin.participant import Values
from twin.physics.pybullet import Physics
from twin.robots.arm import CAN_JOINTS, REST_POSE, TORQUE_LIMITS, ReachingArm
from twin.scenarios.physics_twin import PhysicsTwin
from twin.scenarios.reaching.config import SHOULDER, ReachingConfig, study_to_world, world_to_study

TARGET_RGBA = (0.15, 0.8, 0.2, 1.0)
_HIDDEN = (0.0, 0.0, -10.0)  # where an absent target waits, out of reach and out of view


class ReachingWorld(PhysicsTwin):
    """The arm twin; config is the run's ReachingConfig."""

    def __init__(self, name: str, config: ReachingConfig, can: dict[str, Any], session=None) -> None:
        super().__init__(name, config, can, session)
        self.arm: ReachingArm | None = None
        self.target: int | None = None
        self.target_present = False

    @property
    def bodies(self) -> dict[str, int]:
        """Bodies to draw, by name."""
        return {"floor": self.floor, "arm": self.arm.body, "target": self.target}

    @property
    def visible(self):
        """Bodies that come and go: the target is drawn only while it is shown."""
        return {"target": lambda: self.target_present}

    camera_target = (0.0, 0.0, SHOULDER[2] + 0.15)
    camera_view = (1.36, -1.02, 0.6)  # where the viewer's camera is, from the target, m

    def initialize(self, clock: Clock) -> Values:
        self._clock = clock
        self.physics = Physics(clock.step / self.config.physics_substeps)
        self.floor = self.physics.add_plane()
        self.arm = ReachingArm(self.physics, SHOULDER)
        self.arm.reset(REST_POSE)
        self.target = self.physics.add_sphere(self.config.target_radius, TARGET_RGBA, _HIDDEN)
        client = self.physics.client
        # The target is a stimulus, not an obstacle: the hand passes through it and only the touch counts.
        for link in range(-1, client.getNumJoints(self.arm.body)):
            client.setCollisionFilterPair(self.arm.body, self.target, link, -1, 0)
        self.drivers = self._join_bus(robots.path("arm.dbc"), CAN_JOINTS, TORQUE_LIMITS, TORQUE)
        frames = self._report_state(0)
        return self._outputs(touch=False, frames=frames, torque=np.zeros(len(CAN_JOINTS)))

    def step(self, tick: int, inputs: Values) -> Values:
        self._place_target(inputs)
        torque = self._receive_commands(tick, inputs)
        self.arm.hold_torques(torque, self.config.physics_substeps)
        frames = self._report_state(tick + 1)
        return self._outputs(touch=self._touching(), frames=frames, torque=torque)

    def _place_target(self, inputs: Values) -> None:
        self.target_present = bool(inputs.get("target_present", False))
        position = study_to_world((inputs["target_x"], inputs["target_y"], inputs["target_z"])) \
            if self.target_present else _HIDDEN
        self.physics.client.resetBasePositionAndOrientation(self.target, list(position), [0.0, 0.0, 0.0, 1.0])

    def _touching(self) -> bool:
        if not self.target_present:
            return False
        hand = self.arm.links["hand"]
        return bool(self.physics.client.getClosestPoints(self.arm.body, self.target, 0.0, linkIndexA=hand))

    def _report_state(self, tick: int) -> int:
        q, qd = self.arm.joint_state()
        return self.drivers.send_state(tick, self._clock.time(tick), q, qd)

    def _outputs(self, touch: bool, frames: int, torque) -> Values:
        hand = self.arm.hand_position()
        arm = self.arm.kinematics(hand)
        hand = world_to_study(hand)
        return {
            "arm": arm,
            "hand_x": float(hand[0]), "hand_y": float(hand[1]), "hand_z": float(hand[2]),
            "touch": touch,
            "joint_frames": frames,
            "torque": [float(t) for t in torque],
        }
