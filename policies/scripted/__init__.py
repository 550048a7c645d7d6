"""Scripted baselines, one per scenario."""
