"""Agents saved by an earlier version of twin (tests/fixtures/agents, trained before the scenario plug-in
layout) load and act exactly as they did then: the same trajectory, bit for bit, recorded at the time."""

from __future__ import annotations

import json
import shutil

import pytest

from tests.helpers import REPO, run_summary, run_twin

FIXTURES = REPO / "tests" / "fixtures" / "agents"


# The reaching arm's trajectory is not the same bit for bit on every CPU: recorded on the machine the agent
# was saved on (Intel, AVX-512) and on an AMD EPYC without AVX-512, where it differs from the first tick
# its floating point does (home's does not). A change to what the agent does changes both.
REACHING = {"5564d4761b91355a5a7fd43f9822437c2a7df40898b8c187231a7edeb67b76d6",
            "e9a9b4d41d51b9336e946bfabd8cb41b735cff063918c8ab1963b7134ec7726d"}
HOME = {"615f530cd43df320e989cffd44fdea5849148f22f924381a08d427fd5a571e04"}


@pytest.mark.parametrize("agent, scenario, steps, placement, sha256", [
    ("reaching-ppo", "reaching", 600, (), REACHING),
    ("home-ppo", "home", 1500, (), HOME),
    ("home-ppo", "home", 1500, ("--policy-process",), HOME),
])
def test_a_saved_agent_acts_as_it_did_when_it_was_saved(tmp_path, agent, scenario, steps, placement, sha256):
    summary = run_summary(tmp_path, scenario, "--policy", str(FIXTURES / agent), "--steps", str(steps),
                          "--seed", "7", *placement)
    assert summary["trajectory_sha256"] in sha256
    assert summary["policy_decisions"] > 0


def test_an_agent_of_another_state_version_is_refused(tmp_path):
    folder = tmp_path / "old"
    shutil.copytree(FIXTURES / "reaching-ppo", folder)
    info = json.loads((folder / "agent.json").read_text())
    (folder / "agent.json").write_text(json.dumps({**info, "state_version": 0}))
    result = run_twin("run", "reaching", "--steps", "10", "--policy", str(folder))
    assert result.returncode == 1
    assert result.stderr.strip().splitlines()[-1] == (
        f"twin: error: {folder} was trained on state version 0; this twin gives agents state version 1: "
        f"train it again")
