"""The reaching scenario: who takes part, how they are wired, what a run reports.

Participants, in Gauss-Seidel order within a tick:
    user    UserBehaviour.fmu, reaching profile: presents the targets, scores touches
    policy  the policy participant: encoder frames in, torque frames out over CAN
    world   the PyBullet arm twin on its motor drivers, and the target
"""

from __future__ import annotations

from twin.master import Connection, connect
from twin.scenarios.core import Scenario
from twin.scenarios.reaching import observation
from twin.scenarios.reaching.config import ReachingConfig
from twin.scenarios.reaching.controller import ReachingController
from twin.scenarios.reaching.env import ReachingEnv
from twin.scenarios.reaching.metrics import ReachingMetrics
from twin.scenarios.reaching.task import ReachingTask
from twin.scenarios.reaching.world import ReachingWorld

_TARGET = ("target_x", "target_y", "target_z", "target_present")


class ReachingScenario(Scenario):
    name = "reaching"
    title = "The serial-reaction-time reaching task of the Reacher study (van Sinttruije 2023)"
    config_class = ReachingConfig
    world = ReachingWorld
    controller = ReachingController
    observation = observation
    metrics_class = ReachingMetrics
    rescoring = None  # a decision every tick, from the target and the arm's state
    env, env_id = ReachingEnv, "twin/Reaching-v0"
    task = ReachingTask
    flags = {"steps": "steps", "seed": "seed", "p_right": "p_right"}
    # Read by the metrics (reward, touches, the centering measure), the env's info and the task's phase.
    user_reads = tuple(f"reaching.{name}" for name in ("reward", "targets_presented", "targets_touched", "isi_end",
                                                        "curriculum_phase"))

    def connections(self) -> list[Connection]:
        pairs = [
            ("world.touch", "user.reaching.touch"),
            ("world.hand_x", "user.reaching.hand_x"),
            ("world.hand_y", "user.reaching.hand_y"),
            ("world.hand_z", "user.reaching.hand_z"),
            ("world.joint_frames", "policy.joint_frames"),
            ("world.arm", "policy.arm"),
            ("policy.can_frames", "world.command_frames"),
            ("policy.safe", "world.safe_torque_off"),
        ]
        pairs += [(f"user.reaching.{name}", f"policy.{name}") for name in observation.INPUTS if name != "arm"]
        pairs += [(f"user.reaching.{name}", f"world.{name}") for name in _TARGET]
        return connect(pairs)

    def safe_outputs(self, name):
        if name == "user":
            return {"reaching.reward": 0.0}  # of the rewards, the one that crosses (the contract's)
        return super().safe_outputs(name)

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
