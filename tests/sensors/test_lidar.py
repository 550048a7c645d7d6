"""LiDAR ray casts and the blocked-path test, against obstacles placed in a PyBullet world."""

import math

import numpy as np
import pytest

from twin.physics.pybullet import Physics, pybullet
from twin.sensors.lidar import Lidar, blocked_path


def world_with_box(x, y, half=0.1):
    physics = Physics(0.01)
    c = physics.client
    shape = c.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[half, half, 1.0])
    c.createMultiBody(0.0, shape, -1, [x, y, 1.0])
    return physics, Lidar(c, rays=181, fov=math.radians(240), max_range=8.0)


def blocked(lidar, yaw=0.0):
    ranges = lidar.scan(0.0, 0.0, yaw)
    return blocked_path(ranges, lidar.angles, half_width=0.4, lookahead=1.5, body_radius=0.3)


def test_ranges_measure_the_distance_to_the_obstacle():
    physics, lidar = world_with_box(3.0, 0.0)
    ranges = lidar.scan(0.0, 0.0, 0.0)
    ahead = ranges[np.argmin(np.abs(lidar.angles))]
    assert ahead == pytest.approx(2.9, abs=0.01)  # the box's near face
    assert ranges[0] == pytest.approx(8.0)  # nothing behind
    physics.close()


@pytest.mark.parametrize("x, y, expected", [
    (1.2, 0.0, True),    # in the lane, within reach
    (1.7, 0.2, True),    # near face at 1.6 m: 1.3 m beyond the body, inside the 1.5 m lookahead
    (2.2, 0.0, False),   # in the lane, beyond the lookahead
    (1.0, 0.9, False),   # close, but beside the lane
    (-1.0, 0.0, False),  # behind
])
def test_blocked_path_sees_only_the_lane_ahead(x, y, expected):
    physics, lidar = world_with_box(x, y)
    assert blocked(lidar) is expected
    physics.close()


def test_the_lane_turns_with_the_robot():
    physics, lidar = world_with_box(0.0, 1.2)
    assert not blocked(lidar, yaw=0.0)
    assert blocked(lidar, yaw=math.pi / 2)
    physics.close()
