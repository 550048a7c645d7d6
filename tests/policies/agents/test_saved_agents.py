"""Agents saved by an earlier version of twin (tests/fixtures/agents, trained before the scenario plug-in
layout) load and act exactly as they did then: the same trajectory, bit for bit, recorded at the time."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest

from tests.helpers import REPO, run_summary, run_twin

FIXTURES = REPO / "tests" / "fixtures" / "agents"


# The reaching arm's trajectory is not the same bit for bit on every CPU: it was recorded on the machine the
# agent was saved on (Intel, AVX-512) and on an AMD EPYC without AVX-512, where it differs from the first tick
# its floating point does (home's does not). A change to what the agent does changes both. Since only the
# user model's outputs the scenario reads cross (issue 13), the hashes cover fewer outputs: re-recorded on the
# AMD EPYC, where every figure of both runs is what it was before (e9a9b4d4… and 615f530c… then); the Intel
# machine's is yet to be re-recorded. Home's hash covers the request's target since the intent-change
# latency judges responses by it (bed658a4… before, with every action the same: checked by hashing without it).
REACHING = {"783dd73b5c767a057c112bae439616d9200948a3d3732a8e9a468d80fc2665d6"}
HOME = {"0aa879ce76e59a5ec0fa6c2765c2f9cf93291b67fc8065ff5eca47cca23565fe"}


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


def test_an_agent_whose_history_is_of_something_unknown_is_refused(tmp_path):
    folder = tmp_path / "edited"
    shutil.copytree(FIXTURES / "home-ppo", folder)
    info = json.loads((folder / "agent.json").read_text())
    assert "history_of" not in info  # saved before the field: it loads as a history of ticks (test above)
    (folder / "agent.json").write_text(json.dumps({**info, "history_of": "words"}))
    result = run_twin("run", "home", "--steps", "10", "--policy", str(folder))
    assert result.returncode == 1
    assert result.stderr.strip().splitlines()[-1] == (
        f"twin: error: {folder / 'agent.json'} is broken: history_of is one of ticks, decisions, got 'words'")


def test_an_agent_of_another_scenario_is_refused_before_the_learners_are_imported(tmp_path):
    """So `twin run hallway --policy HOME_AGENT` answers in half a second (torch alone takes seconds), and its
    --summary-json says why, as for any run that ends in an error."""
    folder, summary = FIXTURES / "home-ppo", tmp_path / "summary.json"
    refused = subprocess.run([sys.executable, "-c", "import sys; from twin_cli.main import main; code = main(["
                              f"'run', 'hallway', '--policy', {str(folder)!r}, '--summary-json', {str(summary)!r}]); "
                              "print(code, sorted({'torch', 'stable_baselines3'} & set(sys.modules)))"],
                             capture_output=True, text=True, cwd=REPO)
    line = f"{folder} was trained for the home scenario, not hallway"
    assert refused.stdout.split("\n")[0] == "1 []"
    assert refused.stderr.strip() == f"twin: error: {line}"
    assert json.loads(summary.read_text()) == {"status": "error", "error": line, "steps": 0}


@pytest.mark.parametrize("record, problem", [
    ({"scenario": "home", "colour": 1}, "missing algo, intent; unknown colour"),
    ([1], "not a JSON object"),
])
def test_a_broken_agent_record_is_refused_naming_what_is_wrong(tmp_path, record, problem):
    from policies.agents.info import AgentInfo
    from twin.errors import TwinError

    (tmp_path / "agent.json").write_text(json.dumps(record))
    with pytest.raises(TwinError) as refused:
        AgentInfo.load(tmp_path)
    assert str(refused.value) == f"{tmp_path / 'agent.json'} is broken: {problem}"
