"""Parameters of the hallway scenario; defaults follow the hallway study and common data on walking."""

from __future__ import annotations

import math
from dataclasses import dataclass

from twin.config import setting
from twin.scenarios.user_behaviour import Scenario

# The study's Table 3: of the frames with one person detected, how many had at least 2, 3, 4, 5.
_AT_LEAST = (2736825, 381775, 161800, 40325, 2725)
COUNT_WEIGHTS = [round((_AT_LEAST[i] - (_AT_LEAST[i + 1] if i < 4 else 0)) / _AT_LEAST[0], 6) for i in range(5)]

MOTIONS = ("go", "slow", "stop", "keep_right", "follow")  # the controller's motions (controller.py)


@dataclass(frozen=True)
class HallwayConfig:
    steps: int = setting(900, "run", "control steps in an episode", minimum=1,
                       maximum=100_000_000)
    seed: int = setting(0, "run", "seed of the people, the detector noise and random policies",
                      minimum=0, maximum=2**31 - 1)
    control_step: float = setting(0.1, "run", "seconds per control step (camera and LiDAR rate)", minimum=0.01,
                                  maximum=10.0)
    physics_substeps: int = setting(10, "run", "base motion and bumper checks per control step", minimum=1,
                                  maximum=1000)

    length: float = setting(30.0, "corridor", "corridor length, m", minimum=8.0, maximum=1000.0)
    width: float = setting(2.4, "corridor", "corridor width, m (a hospital corridor: 2.4 m)", minimum=1.6,
                           maximum=50.0)
    wall_height: float = setting(2.5, "corridor", "wall height, m", minimum=0.5)
    door_spacing: float = setting(5.0, "corridor", "distance between doors along each wall, m", minimum=1.5)
    door_width: float = setting(1.2, "corridor", "door width, m", minimum=0.6)

    pedestrians: int = setting(0, "people", "people in the corridor, 1-5; 0 draws the count from count_weights",
                               minimum=0, maximum=5)
    count_weights: list[float] = setting(COUNT_WEIGHTS, "people",
                                         "relative frequency of 1, 2, 3, 4, 5 people (the study's Table 3)",
                                         minimum=0.0, shape=(5,))
    speed_mean: float = setting(1.34, "people", "mean preferred walking speed, m/s (Weidmann)", minimum=0.1)
    speed_sd: float = setting(0.26, "people", "sd of the preferred walking speed, m/s", minimum=0.0)
    speed_min: float = setting(0.8, "people", "slowest preferred walking speed, m/s", minimum=0.1)
    speed_max: float = setting(1.7, "people", "fastest preferred walking speed, m/s", minimum=0.1)
    body_radius: float = setting(0.25, "people", "radius of a person's body, m", minimum=0.1)
    personal_space: float = setting(1.2, "people", "reach of the social repulsion, m (Hall's personal zone)",
                                    minimum=0.3)
    step_aside_probability: float = setting(0.7, "people", "P(a blocking person makes way when the robot asks)",
                                            0.0, 1.0)
    greeting_patience: float = setting(4.0, "people", "s a greeting waits for the robot's answer", minimum=0.5)
    block_patience: float = setting(30.0, "people", "s a blocking person stays unless asked to make way", minimum=1.0)
    guide_speed: float = setting(0.8, "people", "walking speed of a guide, m/s", minimum=0.2)
    guide_stop_duration: float = setting(2.0, "people", "length of the guide's sudden stop, s", minimum=0.5)
    oops_window: float = setting(3.0, "people", "s after a sudden stop within which 'oops' mitigates it", minimum=0.5)
    event_start: float = setting(4.0, "people", "robot position of the first event, m", minimum=0.0)
    event_spacing: float = setting(8.0, "people", "distance the robot drives between events, m", minimum=1.0)

    start_x: float = setting(1.0, "robot", "start position along the corridor, m", minimum=0.5)
    goal_x: float = setting(27.0, "robot", "goal position along the corridor, m", minimum=1.0)
    cruise_speed: float = setting(0.6, "robot", "speed of the 'go' motion, m/s", minimum=0.05, maximum=1.0)
    slow_speed: float = setting(0.25, "robot", "speed of the 'slow' motion, m/s", minimum=0.05, maximum=1.0)
    safety_distance: float = setting(0.45, "robot", "the controller stops when the LiDAR sees anything this close "
                                                     "ahead of the base, m", minimum=0.0)
    watchdog_s: float = setting(0.3, "robot", "wheel drivers stop after this long without a valid command, s",
                                minimum=0.0)

    camera_width: int = setting(640, "camera", "image width, px", minimum=16, maximum=8192)
    camera_height: int = setting(480, "camera", "image height, px", minimum=16, maximum=8192)
    fx: float = setting(525.0, "camera", "focal length x, px (Kinect v1)", minimum=1.0)
    fy: float = setting(525.0, "camera", "focal length y, px", minimum=1.0)
    cx: float = setting(319.5, "camera", "principal point x, px", minimum=0.0)
    cy: float = setting(239.5, "camera", "principal point y, px", minimum=0.0)
    keypoint_noise: float = setting(0.05, "camera", "sd of the keypoint score noise", minimum=0.0)

    lidar_rays: int = setting(181, "lidar", "beams per scan", minimum=3, maximum=10_000)
    lidar_fov_deg: float = setting(240.0, "lidar", "field of view, degrees", minimum=10.0, maximum=360.0)
    lidar_range: float = setting(8.0, "lidar", "maximum range, m", minimum=1.0)
    blocked_distance: float = setting(1.5, "lidar", "the path is blocked by anything this far ahead of the base, m",
                                      minimum=0.1)
    blocked_margin: float = setting(0.1, "lidar", "lane half-width beyond the robot's radius, m", minimum=0.0)

    can_timeout_s: float = setting(2.0, "can", "how long a CAN node waits for a tick's frames from another "
                                               "process, s", minimum=0.001)
    sound_window_s: float = setting(1.5, "metrics", "a sound counts as the demonstrator's if played within this "
                                                    "many s of it", minimum=0.0)
    demonstrator: str = setting("onset", "metrics", "when the demonstrator (the reference and the teacher) plays "
                                "a due sound: 'onset', as the event begins; 'state', also while the event is "
                                "still unanswered", choices=("onset", "state"))

    def __post_init__(self) -> None:
        if self.goal_x >= self.length - 0.5 or self.goal_x <= self.start_x:
            raise ValueError("field 'robot.goal_x' must lie between robot.start_x and the corridor's end")
        if self.speed_min > self.speed_max:
            raise ValueError("field 'people.speed_min' must not exceed people.speed_max")
        if sum(self.count_weights) <= 0:
            raise ValueError("field 'people.count_weights' must not be all zero")

    @property
    def lidar_fov(self) -> float:
        return math.radians(self.lidar_fov_deg)

    def fmu_start_values(self) -> dict:
        values = {"scenario": int(Scenario.HALLWAY), "seed": self.seed, "control_period": self.control_step}
        for name in ("length", "width", "pedestrians", "speed_mean", "speed_sd", "speed_min", "speed_max",
                     "body_radius", "personal_space", "event_start", "event_spacing", "step_aside_probability",
                     "greeting_patience", "block_patience", "guide_speed", "guide_stop_duration", "oops_window"):
            values[f"hallway.{name}"] = getattr(self, name)
        for i, weight in enumerate(self.count_weights):
            values[f"hallway.count_weight_{i + 1}"] = weight
        return values
