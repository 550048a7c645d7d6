"""The reaching scenario: who takes part, how they are wired, what a run reports.

Participants, in Gauss-Seidel order within a tick:
    user    UserBehaviour.fmu, reaching profile: presents the targets, scores touches
    policy  the policy service: encoder frames in, torque frames out over CAN
    robot   the PyBullet arm twin on its motor drivers
"""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Any

from twin.master import Connection, connect
from twin.participant import ParticipantSpec, Values
from twin.scenarios.reaching.config import ReachingConfig
from twin.scenarios.reaching.metrics import ReachingMetrics
from twin.scenarios.reaching.observation import INPUTS as OBSERVATION_INPUTS

_TARGET = ("target_x", "target_y", "target_z", "target_present")


class ReachingScenario:
    name = "reaching"
    order = ("user", "policy", "robot")
    # Zenoh topics the master publishes each participant's outputs on.
    topics = {"user": "user/observation", "policy": "policy/action", "robot": "robot/state"}

    def __init__(self, config: ReachingConfig, fmu: Path, policy: str = "scripted") -> None:
        self.config, self.fmu, self.policy = config, Path(fmu), policy

    def specs(self, can: dict[str, Any], policy_extra: dict[str, Any] | None = None) -> list[ParticipantSpec]:
        """Participant specs in stepping order; `can` is the CAN bus spec both CAN nodes join."""
        reaching = asdict(self.config)
        return [
            ParticipantSpec("fmu", "user", {"path": str(self.fmu), "start": self.config.fmu_start_values()}),
            ParticipantSpec("policy", "policy", {"policy": self.policy, "scenario": self.name, "seed": self.config.seed,
                                                 "can": can, "can_timeout": self.config.can_timeout_s,
                                                 **(policy_extra or {})}),
            ParticipantSpec("reaching.robot", "robot", {"reaching": reaching, "can": can}),
        ]

    @staticmethod
    def connections() -> list[Connection]:
        pairs = [
            ("robot.touch", "user.reaching.touch"),
            ("robot.hand_x", "user.reaching.hand_x"),
            ("robot.hand_y", "user.reaching.hand_y"),
            ("robot.hand_z", "user.reaching.hand_z"),
            ("robot.joint_frames", "policy.joint_frames"),
            ("robot.arm", "policy.arm"),
            ("policy.can_frames", "robot.torque_frames"),
            ("policy.safe", "robot.safe_torque_off"),
        ]
        pairs += [(f"user.reaching.{name}", f"policy.{name}") for name in OBSERVATION_INPUTS if name != "arm"]
        pairs += [(f"user.reaching.{name}", f"robot.{name}") for name in _TARGET]
        return connect(pairs)

    @staticmethod
    def safe_outputs(name: str) -> Values:
        """What a missed step of a remote participant is replaced by."""
        if name == "policy":
            from policies.service import safe_outputs

            return safe_outputs()
        if name == "user":
            return {"reaching.reward": 0.0, "reaching.reward_touch": 0.0, "reaching.penalty_motion": 0.0}
        return {}

    @staticmethod
    def metrics() -> ReachingMetrics:
        return ReachingMetrics()
