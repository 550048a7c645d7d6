"""What the hallway robot's policy observes, as one vector.

    [0:500]    keypoints: 5 people x 25 BODY_25 parts x (pixel_x, pixel_y, point_z, score),
               the study's OpenPose features; detected people first, nearest first; zeros if undetected
    [500]      blocked_path: 1 when the LiDAR sees something in the lane ahead
    [501]      obstacle_ahead: distance from the base to the nearest LiDAR point in the lane ahead, m
    [502:507]  odometry from the wheel encoders: x, y, yaw, forward speed, turn rate
    [507]      speaking: 1 while the speaker plays a sound
"""

from __future__ import annotations

import numpy as np

PEOPLE, PARTS, FIELDS = 5, 25, 4
PIXEL, DEPTH, SCORE = slice(0, 2), 2, 3  # the fields of a keypoint: pixel_x, pixel_y; point_z (m); score
KEYPOINTS = slice(0, PEOPLE * PARTS * FIELDS)
BLOCKED = 500
AHEAD = 501
ODOMETRY = slice(502, 507)
SPEED, TURN_RATE = 505, 506  # the odometry's forward speed and turn rate
SPEAKING = 507
SIZE = 508
INPUTS = ("keypoints", "blocked_path", "obstacle_ahead", "speaking")


def observe(inputs, odometry) -> np.ndarray:
    vector = np.zeros(SIZE)
    vector[KEYPOINTS] = inputs["keypoints"]
    vector[BLOCKED] = float(inputs["blocked_path"])
    vector[AHEAD] = float(inputs["obstacle_ahead"])
    vector[ODOMETRY] = odometry
    vector[SPEAKING] = float(inputs["speaking"])
    return vector


def keypoints(vector: np.ndarray) -> np.ndarray:
    """The keypoint block as PEOPLE x PARTS x FIELDS."""
    return vector[KEYPOINTS].reshape(PEOPLE, PARTS, FIELDS)
