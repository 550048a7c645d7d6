"""The hallway scenario: a mobile robot drives down a hospital corridor and meets people.

Participants, in Gauss-Seidel order within a tick:
    user    UserBehaviour.fmu, hallway profile: 1-5 people, one of them playing the three events
    policy  the policy participant: wheel encoders in, wheel speeds out over CAN; a sound each step
    world   the PyBullet twin: the robot on its wheel drivers, LiDAR, head camera, speaker, people's bodies
"""

from __future__ import annotations

from twin.master import Connection, connect
from twin.scenarios.core import Scenario
from twin.scenarios.hallway import observation
from twin.scenarios.hallway.config import HallwayConfig
from twin.scenarios.hallway.controller import HallwayController
from twin.scenarios.hallway.env import HallwayEnv
from twin.scenarios.hallway.metrics import HallwayMetrics
from twin.scenarios.hallway.task import HallwayTask
from twin.scenarios.hallway.world import MAX_PEOPLE, PERSON_FIELDS, HallwayWorld
from twin.scenarios.user_behaviour import EVENTS, SOUNDS


class HallwayScenario(Scenario):
    name = "hallway"
    title = "A mobile robot meets people in a hospital hallway (the hallway study, University of Twente)"
    config_class = HallwayConfig
    world = HallwayWorld
    controller = HallwayController
    observation = observation
    metrics_class = HallwayMetrics
    rescoring = None  # a decision every tick, from what the robot perceives and its odometry
    env, env_id = HallwayEnv, "twin/Hallway-v0"
    task = HallwayTask
    flags = {"steps": "steps", "seed": "seed", "pedestrians": "pedestrians"}
    # Read by the metrics (events, reward), the demonstrator (the actor's state, the sudden stop), the env's
    # info and the task's ground truth (the event).
    user_reads = ("hallway.person0.state", "hallway.sudden_stop", "hallway.event", "hallway.pedestrian_count",
                  *(f"hallway.events_{what}_{e}" for e in EVENTS for what in ("presented", "handled")))

    @classmethod
    def ros2_mapping(cls):
        from twin.scenarios.hallway.ros2 import HallwayRos2  # the bridge's Zenoh only when a bridge runs

        return HallwayRos2()

    def connections(self) -> list[Connection]:
        pairs = [
            ("world.pose_x", "user.hallway.robot_x"),
            ("world.pose_y", "user.hallway.robot_y"),
            ("world.pose_yaw", "user.hallway.robot_heading"),
            ("world.speed", "user.hallway.robot_speed"),
            ("world.sound_started", "user.hallway.sound"),
            ("world.person_contact", "user.hallway.collision"),
            ("world.joint_frames", "policy.joint_frames"),
            ("policy.sound", "world.sound"),
            ("policy.can_frames", "world.command_frames"),
            ("policy.safe", "world.safe_torque_off"),
        ]
        pairs += [(f"world.{name}", f"policy.{name}") for name in observation.INPUTS]
        pairs += [(f"user.hallway.person{i}.{f}", f"world.person{i}.{f}") for i in range(MAX_PEOPLE)
                  for f in PERSON_FIELDS]
        return connect(pairs)

    def summary_lines(self, s):
        handled = ", ".join(f"{e} {s['events_handled'][e]}/{s['events_presented'][e]}" for e in EVENTS)
        goal = "not reached" if s["time_to_goal_s"] is None else f"{s['time_to_goal_s']:.1f} s"
        recall = ", ".join(f"{k} {v:.2f}" for k, v in s["sound_recall"].items() if v is not None and k != SOUNDS[0])
        people = "1 person" if s["pedestrians"] == 1 else f"{s['pedestrians']} people"
        return [f"  {people}; events handled {handled}; collisions {s['collisions']}; "
                f"goal {goal}; return {s['episode_return']:.2f}",
                f"  sound recall against the demonstrator: {recall or 'n/a'}"]
