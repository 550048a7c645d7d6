"""Sensors of the twin's robots: a 2-D LiDAR and an RGB-D head camera with a body-keypoint detector."""
