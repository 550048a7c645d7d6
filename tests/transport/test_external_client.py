"""A whole episode driven by an external policy that imports only zenoh and the standard library."""

import ast
import json
import subprocess
import sys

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


def test_external_client_drives_a_whole_episode(tmp_path, port, user_fmu):
    summary = tmp_path / "summary.json"
    twin = subprocess.Popen([sys.executable, "-m", "twin", "run", "reaching", "--policy", "external",
                             "--zenoh-port", str(port), "--summary-json", str(summary)], cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # The client runs in a clean interpreter: only the zenoh package and the standard library.
        client = subprocess.run([sys.executable, "-I", str(CLIENT), "--endpoint", f"tcp/127.0.0.1:{port}"],
                                capture_output=True, text=True, timeout=120)
        out, err = twin.communicate(timeout=120)
    finally:
        twin.kill()
    assert client.returncode == 0, client.stderr
    assert "episode over after 4000 steps" in client.stdout
    assert twin.returncode == 0, err
    result = json.loads(summary.read_text())
    assert result["steps"] == 4000 and result["policy_timeouts"] == 0
    assert result["targets_touched"] >= 0.8 * result["targets_presented"] > 0


def test_external_policy_that_never_comes_is_a_clear_error(port, user_fmu):
    result = run_twin("run", "reaching", "--policy", "external", "--zenoh-port", str(port), "--connect-timeout", "1",
                      "--steps", "10")
    assert result.returncode == 1
    assert "participant 'policy' did not appear on twin/0/participant/policy/* within 1 s" in result.stderr
    assert "Traceback" not in result.stderr
