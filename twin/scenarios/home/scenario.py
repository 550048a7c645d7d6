"""The home-assistant scenario: a service robot in a flat helps a person whose intents change.

Participants, in Gauss-Seidel order within a tick:
    user    UserBehaviour.fmu, home profile: hidden intents and behaviour categories, multimodal
            observations, sparse feedback
    policy  the policy participant: decides the next action when the robot is free, drives the wheels over CAN
    world   the PyBullet twin: the robot on its wheel drivers, the flat, its objects and the person
"""

from __future__ import annotations

from twin.master import Connection, connect
from twin.scenarios.core import Scenario
from twin.scenarios.home import observation
from twin.scenarios.home.config import HomeConfig
from twin.scenarios.home.controller import HomeController
from twin.scenarios.home.env import HomeEnv
from twin.scenarios.home.metrics import HomeMetrics
from twin.scenarios.home.task import HomeTask
from twin.scenarios.home.world import HomeWorld
from twin.scenarios.user_behaviour import TASKS


class HomeScenario(Scenario):
    name = "home"
    title = "A service robot at home with a person whose intents change, under sparse feedback (study 000)"
    config_class = HomeConfig
    world = HomeWorld
    controller = HomeController
    observation = observation
    metrics_class = HomeMetrics
    rescoring = ("the robot decides only when its last action has ended and its observation holds the action "
                 "under way, so another policy would be asked at other ticks and see other observations")
    env, env_id = HomeEnv, "twin/HomeAssistant-v0"
    task = HomeTask
    flags = {"steps": "steps", "seed": "seed", "sparsity": "sparsity"}
    # Read by the metrics (tasks, intent-change latency; the reward reads the policy's inputs), the env's info
    # and the task's ground truth (intent, category).
    # The request's target only sharpens the latency's judgement (metrics.py): a model without it runs.
    user_optional = (*Scenario.user_optional, "home.request_target")
    user_reads = ("home.intent", "home.category", "home.request_active", "home.request_target", "home.intent_changes",
                  *(f"home.tasks_{what}_{t}" for t in TASKS for what in ("requested", "completed")))

    def connections(self) -> list[Connection]:
        pairs = [
            ("world.room", "user.home.robot_room"),
            ("world.near_user", "user.home.robot_near_user"),
            ("world.holding", "user.home.robot_holding"),
            ("world.placed_object", "user.home.placed_object"),
            ("world.collision", "user.home.collision"),
            ("policy.action_kind", "user.home.action_kind"),
            ("policy.action_arg", "user.home.action_arg"),
            ("policy.action_done", "user.home.action_done"),
            ("world.joint_frames", "policy.joint_frames"),
            ("policy.can_frames", "world.command_frames"),
            ("policy.safe", "world.safe_torque_off"),
            ("policy.pick", "world.pick"),
            ("policy.place", "world.place"),
        ]
        pairs += [(f"user.home.{name}", f"policy.home.{name}") for name in observation.FMU_INPUTS]
        pairs += [(f"world.{name}", f"policy.{name}") for name in observation.WORLD_INPUTS]
        return connect(pairs)

    def summary_lines(self, s):
        rates = ", ".join(f"{t} {s['tasks_completed'][t]}/{s['tasks_requested'][t]}" for t in TASKS)
        latency = s["intent_change_latency_s"]
        return [f"  tasks completed {rates} ({s['sparsity']} feedback, {100 * s['feedback_fraction']:.0f}% of steps)",
                f"  intent-change latency {'n/a' if latency is None else f'{latency:.2f} s'} over "
                f"{s['intent_changes_followed']} change(s); return {s['episode_return']:.2f}"]
