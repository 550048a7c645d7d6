"""A 2-D LiDAR by PyBullet ray casts, and the blocked-path test made on its scan."""

from __future__ import annotations

import math

import numpy as np


class Lidar:
    """rays: beams over fov (rad), centred ahead; max_range: m; height: m above the floor.

    Ranges are measured from the robot's centre; beams start at `start` m from
    it, outside the robot's own body.
    """

    def __init__(self, client, rays: int = 181, fov: float = math.radians(240), max_range: float = 8.0,
                 height: float = 0.38, start: float = 0.32) -> None:
        self.client, self.max_range, self.height, self.start = client, max_range, height, start
        self.angles = np.linspace(-fov / 2, fov / 2, rays)

    def scan(self, x: float, y: float, yaw: float) -> np.ndarray:
        """Range of every beam; max_range where nothing is hit."""
        directions = np.stack([np.cos(self.angles + yaw), np.sin(self.angles + yaw)], axis=1)
        origin = np.array([x, y])
        starts = origin + self.start * directions
        ends = origin + self.max_range * directions
        z = np.full((len(self.angles), 1), self.height)
        hits = self.client.rayTestBatch(np.hstack([starts, z]).tolist(), np.hstack([ends, z]).tolist())
        fractions = np.array([hit[2] if hit[0] >= 0 else 1.0 for hit in hits])
        return self.start + fractions * (self.max_range - self.start)


def blocked_path(ranges: np.ndarray, angles: np.ndarray, half_width: float, lookahead: float,
                 body_radius: float) -> bool:
    """Whether the scan has a point in the lane ahead: |lateral| < half_width, 0 < forward - body_radius < lookahead."""
    forward = ranges * np.cos(angles)
    lateral = ranges * np.sin(angles)
    ahead = (forward > body_radius) & (forward < body_radius + lookahead) & (np.abs(lateral) < half_width)
    return bool(np.any(ahead))
