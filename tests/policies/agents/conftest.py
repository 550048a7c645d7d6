"""A small trained agent the agent tests share (trained once per session, as a user would)."""

from pathlib import Path

import pytest

from tests.helpers import run_twin


@pytest.fixture(scope="session")
def hallway_agent(tmp_path_factory, user_fmu) -> Path:
    """An intent-aware hallway PPO agent after 512 steps (its belief fitted on one FMU episode)."""
    folder = tmp_path_factory.mktemp("agents") / "hallway"
    run_twin("train", "hallway", "--steps", "512", "--belief-episodes", "1", "--eval-every", "100000",
             "--out", str(folder), check=True, timeout=600)
    return folder
