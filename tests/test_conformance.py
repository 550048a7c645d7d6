"""`twin protocol check`: the example client keeps every rule in every scenario; a client that breaks rules
is told which, with what it sent, and the exit code counts them."""

import sys

import pytest

from tests.helpers import REPO, run_twin

CLIENT = REPO / "examples" / "external_policy.py"
RULES = ["joins", "init", "steps", "gap", "newest", "foreign", "malformed", "terminate", "exits"]

# Answers the tick it was sent (not n + 1) with torques beyond the limits, answers another run's queries,
# crashes on a malformed one and never reports.
BAD = """
import json, os, queue, sys
import zenoh
config = zenoh.Config.from_file(os.environ["TWIN_CLIENT_CONFIG"])
config.insert_json5("listen/endpoints", "[]")
queries = queue.Queue()
with zenoh.open(config) as session:
    session.declare_queryable("twin/0/participant/policy/*", queries.put)
    token = session.liveliness().declare_token("twin/0/participant/policy/alive")
    while True:
        try:
            query = queries.get(timeout=5)
        except queue.Empty:
            sys.exit(3)
        with query:
            message = json.loads(query.payload.to_bytes())
            operation = str(query.key_expr).rsplit("/", 1)[-1]
            if operation == "step":
                reply = {"v": 1, "type": "outputs", "run": message["run"], "tick": message["tick"],
                         "outputs": {"torque": [20, 0, 0, 0]}}
            elif operation == "init":
                reply = {"v": 1, "type": "outputs", "run": message["run"], "tick": 0, "outputs": {}}
            else:
                continue
            query.reply(query.key_expr, json.dumps(reply))
"""


@pytest.mark.parametrize("scenario", ["reaching", "hallway", "home"])
def test_the_example_client_keeps_every_rule(scenario):
    result = run_twin("protocol", "check", scenario, "--", sys.executable, "-I", str(CLIENT), "--zenoh-config",
                      "{config}", timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    for rule in RULES:
        assert f"PASS  {rule:10}" in result.stdout
    assert "conformant: all 9 rules passed" in result.stdout


def test_a_client_that_breaks_rules_is_told_which(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text(BAD)
    result = run_twin("protocol", "check", "reaching", "--timeout", "10", "--", sys.executable, str(bad), timeout=120)
    lines = result.stdout.splitlines()
    assert "PASS  joins" in lines[0] and "PASS  init" in lines[1]
    assert lines[2].startswith("FAIL  steps      step 0: not valid under reaching/policy-step-reply: 20 is greater "
                               "than the maximum of 12.0 (20 of 20 steps wrong)")
    assert any(line.startswith("FAIL  foreign    answered another run's query") for line in lines)
    for rule in ("malformed", "terminate", "exits"):
        assert any(line.startswith(f"FAIL  {rule}") for line in lines), rule
    assert "2 of 9 rules passed" in result.stdout and result.returncode == 7
    assert "JSONDecodeError" in result.stdout  # the client's last lines, to see why


def test_a_client_that_never_joins_or_cannot_start_is_one_line(tmp_path):
    never = run_twin("protocol", "check", "home", "--timeout", "2", "--", sys.executable, "-c", "pass", timeout=60)
    assert never.returncode == 1 and never.stdout.startswith("FAIL  joins      no twin/0/participant/policy/alive")
    missing = run_twin("protocol", "check", "home", "--", str(tmp_path / "nope"), timeout=60)
    assert missing.returncode == 1 and "cannot start" in missing.stderr and "Traceback" not in missing.stderr
    none = run_twin("protocol", "check", "home", timeout=60)
    assert none.returncode == 1 and "give the client's command after --" in none.stderr
