"""OpenPose's BODY_25 keypoints on a standing person.

Positions in the person's frame (x forward, y left, z up, metres) for a
person 1.70 m tall, scaled to the person's height. While waving, the right
elbow and wrist are raised above the shoulder.
"""

from __future__ import annotations

import numpy as np

NAMES = ["nose", "neck", "right_shoulder", "right_elbow", "right_wrist", "left_shoulder", "left_elbow", "left_wrist",
         "mid_hip", "right_hip", "right_knee", "right_ankle", "left_hip", "left_knee", "left_ankle", "right_eye",
         "left_eye", "right_ear", "left_ear", "left_big_toe", "left_small_toe", "left_heel", "right_big_toe",
         "right_small_toe", "right_heel"]
UPPER_BODY = [0, 1, 2, 3, 5, 15, 16, 17, 18]  # the hallway study's upper-body parts
FACE = [0, 15, 16]

_STANDING = np.array([
    (0.10, 0.00, 1.62), (0.00, 0.00, 1.45), (0.00, -0.19, 1.42), (0.00, -0.22, 1.15), (0.05, -0.22, 0.90),
    (0.00, 0.19, 1.42), (0.00, 0.22, 1.15), (0.05, 0.22, 0.90), (0.00, 0.00, 0.95), (0.00, -0.10, 0.95),
    (0.02, -0.10, 0.50), (0.00, -0.10, 0.08), (0.00, 0.10, 0.95), (0.02, 0.10, 0.50), (0.00, 0.10, 0.08),
    (0.09, -0.035, 1.66), (0.09, 0.035, 1.66), (0.00, -0.075, 1.63), (0.00, 0.075, 1.63), (0.15, 0.12, 0.02),
    (0.13, 0.16, 0.02), (-0.05, 0.10, 0.03), (0.15, -0.12, 0.02), (0.13, -0.16, 0.02), (-0.05, -0.10, 0.03),
])
_WAVING = {3: (0.05, -0.32, 1.58), 4: (0.05, -0.36, 1.85)}

# How confidently an OpenPose-like detector finds each part of a clearly visible person, 2 m away.
BASE_SCORE = np.array([0.88, 0.85, 0.8, 0.72, 0.62, 0.8, 0.72, 0.62, 0.7, 0.68, 0.58, 0.5, 0.68, 0.58, 0.5,
                       0.86, 0.86, 0.74, 0.74, 0.42, 0.4, 0.42, 0.42, 0.4, 0.42])


def keypoints(x: float, y: float, heading: float, height: float = 1.70, waving: bool = False) -> np.ndarray:
    """World positions (25 x 3) of a person standing at (x, y) facing `heading`."""
    local = _STANDING.copy()
    if waving:
        for part, position in _WAVING.items():
            local[part] = position
    local *= height / 1.70
    c, s = np.cos(heading), np.sin(heading)
    world = np.empty_like(local)
    world[:, 0] = x + c * local[:, 0] - s * local[:, 1]
    world[:, 1] = y + s * local[:, 0] + c * local[:, 1]
    world[:, 2] = local[:, 2]
    return world
