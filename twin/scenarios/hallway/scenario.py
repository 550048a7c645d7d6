"""The hallway scenario: a mobile robot drives down a hospital corridor and meets people.

Participants, in Gauss-Seidel order within a tick:
    user    UserBehaviour.fmu, hallway profile: 1-5 people, one of them playing the three events
    policy  the policy service: wheel encoders in, wheel speeds out over CAN; a sound each step
    robot   the PyBullet twin: the robot on its wheel drivers, LiDAR, head camera, speaker, people's bodies
"""

from __future__ import annotations

from twin.master import Connection, connect
from twin.participant import ParticipantSpec
from twin.scenarios.core import Scenario
from twin.scenarios.hallway.config import EVENTS, SOUNDS, HallwayConfig
from twin.scenarios.hallway.metrics import HallwayMetrics
from twin.scenarios.hallway.observation import INPUTS as OBSERVATION_INPUTS
from twin.scenarios.hallway.robot import MAX_PEOPLE, PERSON_FIELDS


class HallwayScenario(Scenario):
    name = "hallway"
    title = "A mobile robot meets people in a hospital hallway (the hallway study, University of Twente)"
    config_class = HallwayConfig
    flags = {"steps": "steps", "seed": "seed", "pedestrians": "pedestrians"}

    def specs(self, can, policy_extra=None) -> list[ParticipantSpec]:
        return [
            ParticipantSpec("fmu", "user", {"path": str(self.fmu), "start": self.config.fmu_start_values()}),
            self.policy_spec(can, policy_extra),
            ParticipantSpec("hallway.robot", "robot", {"hallway": self.config_json(), "can": can}),
        ]

    def connections(self) -> list[Connection]:
        pairs = [
            ("robot.pose_x", "user.hallway.robot_x"),
            ("robot.pose_y", "user.hallway.robot_y"),
            ("robot.pose_yaw", "user.hallway.robot_heading"),
            ("robot.speed", "user.hallway.robot_speed"),
            ("robot.sound_started", "user.hallway.sound"),
            ("robot.person_contact", "user.hallway.collision"),
            ("robot.joint_frames", "policy.joint_frames"),
            ("policy.sound", "robot.sound"),
            ("policy.can_frames", "robot.command_frames"),
            ("policy.safe", "robot.safe_torque_off"),
        ]
        pairs += [(f"robot.{name}", f"policy.{name}") for name in OBSERVATION_INPUTS]
        pairs += [(f"user.hallway.person{i}.{f}", f"robot.person{i}.{f}") for i in range(MAX_PEOPLE)
                  for f in PERSON_FIELDS]
        return connect(pairs)

    def metrics(self) -> HallwayMetrics:
        return HallwayMetrics(self.config)

    def summary_lines(self, s):
        handled = ", ".join(f"{e} {s['events_handled'][e]}/{s['events_presented'][e]}" for e in EVENTS)
        goal = "not reached" if s["time_to_goal_s"] is None else f"{s['time_to_goal_s']:.1f} s"
        recall = ", ".join(f"{k} {v:.2f}" for k, v in s["sound_recall"].items() if v is not None and k != SOUNDS[0])
        people = "1 person" if s["pedestrians"] == 1 else f"{s['pedestrians']} people"
        return [f"  {people}; events handled {handled}; collisions {s['collisions']}; "
                f"goal {goal}; return {s['episode_return']:.2f}",
                f"  sound recall against the demonstrator: {recall or 'n/a'}"]
