"""Robots in the twin's physics worlds: what is common in core.py, one small file per robot."""
