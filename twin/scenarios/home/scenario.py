"""The home-assistant scenario: a service robot in a flat helps a person whose intents change.

Participants, in Gauss-Seidel order within a tick:
    user    UserBehaviour.fmu, home profile: hidden intents and behaviour categories, multimodal
            observations, sparse feedback
    policy  the policy service: decides the next action when the robot is free, drives the wheels over CAN
    robot   the PyBullet twin: the robot on its wheel drivers, the flat, its objects and the person
"""

from __future__ import annotations

from twin.master import Connection, connect
from twin.participant import ParticipantSpec
from twin.scenarios.core import Scenario
from twin.scenarios.home.config import TASKS, HomeConfig
from twin.scenarios.home.metrics import HomeMetrics
from twin.scenarios.home.observation import FMU_INPUTS, ROBOT_INPUTS


class HomeScenario(Scenario):
    name = "home"
    title = "A service robot at home with a person whose intents change, under sparse feedback (study 000)"
    config_class = HomeConfig
    flags = {"steps": "steps", "seed": "seed", "sparsity": "sparsity"}

    def specs(self, can, policy_extra=None) -> list[ParticipantSpec]:
        return [
            ParticipantSpec("fmu", "user", {"path": str(self.fmu), "start": self.config.fmu_start_values()}),
            self.policy_spec(can, policy_extra),
            ParticipantSpec("home.robot", "robot", {"home": self.config_json(), "can": can}),
        ]

    def connections(self) -> list[Connection]:
        pairs = [
            ("robot.room", "user.home.robot_room"),
            ("robot.near_user", "user.home.robot_near_user"),
            ("robot.holding", "user.home.robot_holding"),
            ("robot.placed_object", "user.home.placed_object"),
            ("robot.collision", "user.home.collision"),
            ("policy.action_kind", "user.home.action_kind"),
            ("policy.action_arg", "user.home.action_arg"),
            ("policy.action_done", "user.home.action_done"),
            ("robot.joint_frames", "policy.joint_frames"),
            ("policy.can_frames", "robot.command_frames"),
            ("policy.safe", "robot.safe_torque_off"),
            ("policy.pick", "robot.pick"),
            ("policy.place", "robot.place"),
        ]
        pairs += [(f"user.home.{name}", f"policy.home.{name}") for name in FMU_INPUTS]
        pairs += [(f"robot.{name}", f"policy.{name}") for name in ROBOT_INPUTS]
        return connect(pairs)

    def metrics(self) -> HomeMetrics:
        return HomeMetrics(self.config)

    def summary_lines(self, s):
        rates = ", ".join(f"{t} {s['tasks_completed'][t]}/{s['tasks_requested'][t]}" for t in TASKS)
        latency = s["intent_change_latency_s"]
        return [f"  tasks completed {rates} ({s['sparsity']} feedback, {100 * s['feedback_fraction']:.0f}% of steps)",
                f"  intent-change latency {'n/a' if latency is None else f'{latency:.2f} s'} over "
                f"{s['intent_changes_followed']} change(s); return {s['episode_return']:.2f}"]
