"""Agents saved by an earlier version of twin (tests/fixtures/agents, trained before the scenario plug-in
layout) load and act exactly as they did then: the same trajectory, bit for bit, recorded at the time."""

from __future__ import annotations

import json
import shutil

import pytest

from tests.helpers import REPO, run_summary, run_twin

FIXTURES = REPO / "tests" / "fixtures" / "agents"


@pytest.mark.parametrize("agent, scenario, steps, placement, sha256", [
    ("reaching-ppo", "reaching", 600, (), "5564d4761b91355a5a7fd43f9822437c2a7df40898b8c187231a7edeb67b76d6"),
    ("home-ppo", "home", 1500, (), "615f530cd43df320e989cffd44fdea5849148f22f924381a08d427fd5a571e04"),
    ("home-ppo", "home", 1500, ("--policy-process",),
     "615f530cd43df320e989cffd44fdea5849148f22f924381a08d427fd5a571e04"),
])
def test_a_saved_agent_acts_as_it_did_when_it_was_saved(tmp_path, agent, scenario, steps, placement, sha256):
    summary = run_summary(tmp_path, scenario, "--policy", str(FIXTURES / agent), "--steps", str(steps),
                          "--seed", "7", *placement)
    assert summary["trajectory_sha256"] == sha256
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
