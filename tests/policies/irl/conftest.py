"""A small recorded hallway dataset, shared by the tests of twin irl and twin bc."""

from __future__ import annotations

import pytest

from tests.helpers import run_twin


@pytest.fixture(scope="session")
def small_dataset(tmp_path_factory, user_fmu):
    """6 episodes of 300 steps (every event comes in its first 30 s), recorded once; returns its folder."""
    out = tmp_path_factory.mktemp("irl-dataset")
    result = run_twin("record", "hallway", "--episodes", "6", "--steps", "300", "--pedestrians", "2", "--out", str(out),
                      check=True)
    return result.stdout.strip().splitlines()[-1]
