"""Behaviour cloning of the hallway robot's sound, closed loop (the study's baseline learner)."""
