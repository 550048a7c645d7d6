"""A differential-drive service robot like the Kuka iDo: a kinematic base on two speed-controlled wheels.

The wheels' motor drivers get speed setpoints over CAN; each wheel follows
its setpoint within an acceleration limit, and the base moves by exact
unicycle kinematics. The base is kinematic: it does not slide or tip; a
move that would make it touch an obstacle is not made (the bumper stops the
robot), and the contact is reported as a collision.
"""

from __future__ import annotations

import math

import numpy as np

import robots
from twin.physics.pybullet import Physics

JOINTS = ["wheel_left", "wheel_right"]
CAN_JOINTS = ["Left", "Right"]  # the wheels' motor drivers in robots/mobile_base.dbc
WHEEL_RADIUS = 0.1  # m
TRACK = 0.44  # m between the wheels
BASE_RADIUS = 0.3  # m
MAX_WHEEL_SPEED = 10.0  # rad/s: 1 m/s
WHEEL_ACCELERATION = 20.0  # rad/s^2
CAMERA = (0.17, 0.0, 1.25)  # head camera in the base frame, m
LIDAR_HEIGHT = 0.38  # m


def wheel_speeds(v: float, w: float) -> tuple[float, float]:
    """Wheel speeds (rad/s) for forward speed v (m/s) and turn rate w (rad/s)."""
    return (v - 0.5 * TRACK * w) / WHEEL_RADIUS, (v + 0.5 * TRACK * w) / WHEEL_RADIUS


def base_motion(left: float, right: float) -> tuple[float, float]:
    """Forward speed and turn rate of the base for wheel speeds (rad/s)."""
    return WHEEL_RADIUS * (left + right) / 2, WHEEL_RADIUS * (right - left) / TRACK


def integrate(pose, v: float, w: float, dt: float) -> np.ndarray:
    """Pose (x, y, yaw) after dt of constant v and w: exact arcs, straight lines when w is 0."""
    x, y, yaw = pose
    if abs(w) < 1e-9:
        return np.array([x + v * dt * math.cos(yaw), y + v * dt * math.sin(yaw), yaw])
    new_yaw = yaw + w * dt
    return np.array([x + v / w * (math.sin(new_yaw) - math.sin(yaw)), y - v / w * (math.cos(new_yaw) - math.cos(yaw)),
                     math.atan2(math.sin(new_yaw), math.cos(new_yaw))])


class MobileBase:
    """The robot in a Physics world, at (x, y) facing yaw.

    Set `fixtures` (bodies that never move: walls, furniture) and `movers`
    (bodies that do: people) to what the robot must not touch.
    """

    def __init__(self, physics: Physics, x: float, y: float, yaw: float) -> None:
        self.physics, self.client = physics, physics.client
        self.body = physics.load_urdf(robots.path("mobile_base.urdf"), (x, y, 0.0), fixed_base=True)
        joints = {self.client.getJointInfo(self.body, i)[1].decode(): i
                  for i in range(self.client.getNumJoints(self.body))}
        self.wheels = [joints[j] for j in JOINTS]
        self.pose = np.array([x, y, yaw], dtype=float)
        self.wheel_angle = np.zeros(2)
        self.wheel_speed = np.zeros(2)
        self.movers: list[int] = []
        self._fixtures: list[int] = []
        self._low = self._high = np.zeros((0, 2))
        self._place()

    @property
    def fixtures(self) -> list[int]:
        return list(self._fixtures)

    @fixtures.setter
    def fixtures(self, bodies: list[int]) -> None:
        # Their bounding boxes, once: a fixture far from the robot needs no distance query.
        self._fixtures = list(bodies)
        boxes = np.array([[corner[:2] for corner in self.client.getAABB(b)] for b in bodies]).reshape(-1, 2, 2)
        self._low, self._high = boxes[:, 0], boxes[:, 1]

    @property
    def velocity(self) -> tuple[float, float]:
        return base_motion(*self.wheel_speed)

    def _place(self) -> None:
        x, y, yaw = self.pose
        self.client.resetBasePositionAndOrientation(self.body, [x, y, 0.0],
                                                    self.client.getQuaternionFromEuler([0, 0, yaw]))
        for joint, angle, speed in zip(self.wheels, self.wheel_angle, self.wheel_speed):
            self.client.resetJointState(self.body, joint, float(angle), float(speed))

    def clearance(self) -> float:
        """Smallest distance from the robot to an obstacle (negative when they overlap), up to 0.5 m."""
        nearest, reach = 0.5, BASE_RADIUS + 0.5
        position = self.pose[:2]
        close = np.all((position > self._low - reach) & (position < self._high + reach), axis=1)
        near = [b for b, inside in zip(self._fixtures, close) if inside]
        for other in near + self.movers:
            for point in self.client.getClosestPoints(self.body, other, 0.5):
                nearest = min(nearest, point[8])
        return nearest

    def drive(self, setpoints, dt: float, substeps: int) -> bool:
        """Follows the wheel setpoints (rad/s) for dt; True when the bumper stopped a move."""
        bumped = False
        h = dt / substeps
        before = self.clearance()
        for _ in range(substeps):
            change = np.clip(np.asarray(setpoints, dtype=float) - self.wheel_speed, -WHEEL_ACCELERATION * h,
                             WHEEL_ACCELERATION * h)
            self.wheel_speed = np.clip(self.wheel_speed + change, -MAX_WHEEL_SPEED, MAX_WHEEL_SPEED)
            if not self.wheel_speed.any():
                continue
            previous = self.pose
            self.pose = integrate(self.pose, *self.velocity, h)
            self._place()
            after = self.clearance()
            # A move into contact is refused; moving out of an overlap someone else caused is allowed.
            if after <= 0.0 and after < before:
                self.pose, self.wheel_speed = previous, np.zeros(2)
                self._place()
                bumped = True
                continue
            before = after
            self.wheel_angle += self.wheel_speed * h
        self._place()
        return bumped

    def camera_pose(self) -> tuple[np.ndarray, float]:
        """World position of the head camera and its yaw (it looks straight ahead, level)."""
        x, y, yaw = self.pose
        c, s = math.cos(yaw), math.sin(yaw)
        return np.array([x + c * CAMERA[0] - s * CAMERA[1], y + s * CAMERA[0] + c * CAMERA[1], CAMERA[2]]), yaw
