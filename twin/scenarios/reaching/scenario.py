"""The reaching scenario: who takes part, how they are wired, what a run reports.

Participants, in Gauss-Seidel order within a tick:
    user    UserBehaviour.fmu, reaching profile: presents the targets, scores touches
    policy  the policy service: encoder frames in, torque frames out over CAN
    robot   the PyBullet arm twin on its motor drivers
"""

from __future__ import annotations

from twin.master import Connection, connect
from twin.participant import ParticipantSpec
from twin.scenarios.core import Scenario
from twin.scenarios.reaching.config import ReachingConfig
from twin.scenarios.reaching.metrics import ReachingMetrics
from twin.scenarios.reaching.observation import INPUTS as OBSERVATION_INPUTS

_TARGET = ("target_x", "target_y", "target_z", "target_present")


class ReachingScenario(Scenario):
    name = "reaching"
    title = "The serial-reaction-time reaching task of the Reacher study (van Sinttruije 2023)"
    config_class = ReachingConfig
    flags = {"steps": "steps", "seed": "seed", "p_right": "p_right"}

    def specs(self, can, policy_extra=None) -> list[ParticipantSpec]:
        return [
            ParticipantSpec("fmu", "user", {"path": str(self.fmu), "start": self.config.fmu_start_values()}),
            self.policy_spec(can, policy_extra),
            ParticipantSpec("reaching.robot", "robot", {"reaching": self.config_json(), "can": can}),
        ]

    def connections(self) -> list[Connection]:
        pairs = [
            ("robot.touch", "user.reaching.touch"),
            ("robot.hand_x", "user.reaching.hand_x"),
            ("robot.hand_y", "user.reaching.hand_y"),
            ("robot.hand_z", "user.reaching.hand_z"),
            ("robot.joint_frames", "policy.joint_frames"),
            ("robot.arm", "policy.arm"),
            ("policy.can_frames", "robot.command_frames"),
            ("policy.safe", "robot.safe_torque_off"),
        ]
        pairs += [(f"user.reaching.{name}", f"policy.{name}") for name in OBSERVATION_INPUTS if name != "arm"]
        pairs += [(f"user.reaching.{name}", f"robot.{name}") for name in _TARGET]
        return connect(pairs)

    def safe_outputs(self, name):
        if name == "user":
            return {"reaching.reward": 0.0, "reaching.reward_touch": 0.0, "reaching.penalty_motion": 0.0}
        return super().safe_outputs(name)

    def metrics(self) -> ReachingMetrics:
        return ReachingMetrics(self.config.p_right)

    def summary_lines(self, s):
        halves = s.get("hand_x_at_isi_end", {})

        def su(value):
            return "n/a" if value is None else f"{value:+.2f} su"

        mean = s.get("mean_steps_to_touch")
        second = s.get("centering_distance", {}).get("second_half")
        distance = "n/a" if second is None else f"{second:.2f} su"
        return [f"  targets touched {s['targets_touched']} of {s['targets_presented']}, mean steps to touch "
                f"{'n/a' if mean is None else f'{mean:.1f}'}, episode return {s['episode_return']:.3f}",
                f"  hand x at the end of the ISI: first half {su(halves.get('first_half'))}, "
                f"second half {su(halves.get('second_half'))} (optimum {9 * (2 * self.config.p_right - 1):+.2f} su), "
                f"distance to the optimal centering {distance}"]
