"""Simulated people in the twin's worlds: their bodies in PyBullet and their BODY_25 skeletons."""
