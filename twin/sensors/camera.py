"""The head camera: a pinhole model, and an OpenPose-like BODY_25 keypoint detector on it.

Camera frame: x right, y down, z forward (optical axis), as in OpenCV. The
detector does not render images: it projects each person's 25 keypoints
through the intrinsics and scores them as OpenPose tends to (the hallway
study's Figures 5-11): upper-body parts more confidently than lower ones,
less the farther away, lower still when other people crowd the view, much
lower when hidden behind someone, face parts low from behind; parts outside
the image (the legs of a person up close) are not detected.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from twin.people.skeleton import BASE_SCORE, FACE

UNDETECTED = np.zeros(4)


@dataclass(frozen=True)
class PinholeCamera:
    """Intrinsics in pixels (defaults: a Kinect v1 colour camera, 640 x 480)."""

    width: int = 640
    height: int = 480
    fx: float = 525.0
    fy: float = 525.0
    cx: float = 319.5
    cy: float = 239.5

    def to_camera(self, points: np.ndarray, position: np.ndarray, yaw: float) -> np.ndarray:
        """World points (N x 3) in the frame of a level camera at `position` looking along `yaw`."""
        d = np.asarray(points, dtype=float) - position
        c, s = np.cos(yaw), np.sin(yaw)
        return np.stack([d[:, 0] * s - d[:, 1] * c, -d[:, 2], d[:, 0] * c + d[:, 1] * s], axis=1)

    def project(self, camera_points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pixel x, pixel y and depth z of camera-frame points, and which of them land in the image."""
        z = camera_points[:, 2]
        safe = np.where(z > 1e-6, z, 1.0)
        u = self.fx * camera_points[:, 0] / safe + self.cx
        v = self.fy * camera_points[:, 1] / safe + self.cy
        visible = (z > 0.1) & (u >= 0) & (u < self.width) & (v >= 0) & (v < self.height)
        return np.stack([u, v], axis=1), z, visible


class KeypointDetector:
    """BODY_25 detections of people seen by the camera.

    client: PyBullet client, for occlusion rays. rng: numpy Generator for the score noise.
    """

    def __init__(self, camera: PinholeCamera, client, rng: np.random.Generator, noise: float = 0.05,
                 threshold: float = 0.1, max_people: int = 5) -> None:
        self.camera, self.client, self.rng = camera, client, rng
        self.noise, self.threshold, self.max_people = noise, threshold, max_people

    def detect(self, people: list[tuple[int, np.ndarray, float]], position: np.ndarray, yaw: float) -> np.ndarray:
        """people: (body id, 25 x 3 world keypoints, heading) each. Returns max_people x 25 x 4 rows of
        (pixel_x, pixel_y, point_z, score), detected people first, nearest first; zeros elsewhere."""
        out = np.zeros((self.max_people, 25, 4))
        seen = []
        for body, keypoints, heading in people:
            local = self.camera.to_camera(keypoints, position, yaw)
            pixels, depth, visible = self.camera.project(local)
            if visible.any():
                seen.append((float(np.min(depth[visible])), body, keypoints, heading, pixels, depth, visible))
        seen.sort(key=lambda s: s[0])
        crowd = 1.0 / (1.0 + 0.15 * max(0, len(seen) - 1))
        for slot, (_, body, keypoints, heading, pixels, depth, visible) in enumerate(seen[: self.max_people]):
            hidden = self._occluded(body, keypoints, position)
            facing = (np.cos(heading) * (position[0] - keypoints[1, 0])
                      + np.sin(heading) * (position[1] - keypoints[1, 1]))
            score = BASE_SCORE * np.exp(-np.maximum(0.0, depth - 2.0) / 4.0) * crowd
            score = np.where(hidden, 0.2 * score, score)
            if facing < 0:  # seen from behind: no face
                score[FACE] *= 0.1
            score = np.clip(score + self.noise * self.rng.standard_normal(25), 0.0, 1.0)
            detected = visible & (score >= self.threshold)
            out[slot, detected] = np.column_stack([pixels[detected], depth[detected], score[detected]])
        return out

    def _occluded(self, body: int, keypoints: np.ndarray, position: np.ndarray) -> np.ndarray:
        """Keypoints whose line of sight from the camera hits something other than their own body."""
        hits = self.client.rayTestBatch([list(position)] * len(keypoints), keypoints.tolist())
        return np.array([hit[0] >= 0 and hit[0] != body and hit[2] < 0.97 for hit in hits])
