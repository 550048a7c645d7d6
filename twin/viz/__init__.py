"""Meshcat visualisation: a live view served while a run goes on, and a self-contained HTML replay."""
