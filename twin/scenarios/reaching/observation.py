"""The study's 33-element observation, assembled from the robot's and the person's outputs."""

from __future__ import annotations

import numpy as np

from twin.scenarios.reaching.config import SU

SIZE = 33
ARM_SIZE = 29
# Inputs a policy participant needs for it (robot: arm; person: the target).
INPUTS = ("arm", "target_x", "target_y", "target_z", "target_present")


def observe(inputs) -> np.ndarray:
    """Arm kinematics (29), goal position relative to the shoulder in m, world axes (3), goal presence (1)."""
    present = bool(inputs["target_present"])
    goal = SU * np.array([inputs["target_x"], inputs["target_z"], inputs["target_y"]]) if present else np.zeros(3)
    return np.concatenate([np.asarray(inputs["arm"], dtype=float), goal, [1.0 if present else 0.0]])
