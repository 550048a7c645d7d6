"""A whole episode driven by an external policy that imports only zenoh and the standard library."""

import ast
import json
import subprocess
import sys

import pytest

from tests.helpers import REPO, run_twin

CLIENT = REPO / "examples" / "external_policy.py"


def test_the_client_needs_nothing_of_twin():
    tree = ast.parse(CLIENT.read_text())
    imported = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imported |= {alias.name.split(".")[0] for alias in node.names}
        elif isinstance(node, ast.ImportFrom):
            imported.add(node.module.split(".")[0])
    assert "zenoh" in imported
    assert imported - {"zenoh"} <= set(sys.stdlib_module_names), imported


def reaching_went_well(result):
    return result["steps"] == 4000 and result["targets_touched"] >= 0.8 * result["targets_presented"] > 0


def hallway_went_well(result):
    return result["collisions"] == 0 and result["time_to_goal_s"] is not None


def home_went_well(result):
    return sum(result["tasks_completed"].values()) >= 0.4 * sum(result["tasks_requested"].values()) > 0


@pytest.mark.parametrize("scenario, went_well", [("reaching", reaching_went_well), ("hallway", hallway_went_well),
                                                  ("home", home_went_well)])
def test_external_client_drives_a_whole_episode(tmp_path, port, user_fmu, scenario, went_well):
    summary, config = tmp_path / "summary.json", tmp_path / "client.json5"
    twin = subprocess.Popen([sys.executable, "-m", "twin_cli", "run", scenario, "--policy", "external",
                             "--zenoh-port", str(port), "--summary-json", str(summary), "--client-config", str(config)],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # The client runs in a clean interpreter: only the zenoh package and the standard library, and the
        # configuration (endpoint and the run's credentials) the twin wrote for it.
        client = subprocess.run([sys.executable, "-I", str(CLIENT), "--zenoh-config", str(config)],
                                capture_output=True, text=True, timeout=120)
        out, err = twin.communicate(timeout=120)
    finally:
        twin.kill()
    assert client.returncode == 0, client.stderr
    assert twin.returncode == 0, err
    result = json.loads(summary.read_text())
    assert result["policy_timeouts"] == 0
    assert f"episode over after {result['policy_decisions']} decisions" in client.stdout
    assert went_well(result), result


def test_external_policy_that_never_comes_is_a_clear_error(port, user_fmu):
    result = run_twin("run", "reaching", "--policy", "external", "--zenoh-port", str(port), "--connect-timeout", "1",
                      "--steps", "10")
    assert result.returncode == 1
    assert "participant 'policy' did not appear on twin/0/participant/policy/* within 1 s" in result.stderr
    assert "Traceback" not in result.stderr
