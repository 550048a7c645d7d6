"""The study's 33-element observation, assembled from the robot's and the person's outputs.

    [0:29]   ARM      the arm's kinematics (twin.robots.arm: segment positions, quaternions, velocities,
                      angular velocities, hand position)
    [29:32]  GOAL     the target's position relative to the shoulder, m, world axes; zeros when none is shown
    [32]     PRESENT  1 while a target is shown
"""

from __future__ import annotations

import numpy as np

from twin.scenarios.reaching.config import SU

ARM = slice(0, 29)
GOAL = slice(29, 32)
PRESENT = 32
SIZE = 33
# Inputs a policy participant needs for it (robot: arm; person: the target).
INPUTS = ("arm", "target_x", "target_y", "target_z", "target_present")


def observe(inputs) -> np.ndarray:
    """Arm kinematics, goal position, goal presence (see the layout above)."""
    present = bool(inputs["target_present"])
    goal = SU * np.array([inputs["target_x"], inputs["target_z"], inputs["target_y"]]) if present else np.zeros(3)
    return np.concatenate([np.asarray(inputs["arm"], dtype=float), goal, [1.0 if present else 0.0]])
