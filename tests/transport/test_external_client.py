"""A whole episode driven by an external policy that imports only zenoh and the standard library."""

import ast
import collections
import contextlib
import json
import subprocess
import sys
import time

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
    summary, config, trace = tmp_path / "summary.json", tmp_path / "client.json5", tmp_path / "trace.jsonl"
    twin = subprocess.Popen([sys.executable, "-m", "twin_cli", "run", scenario, "--policy", "external",
                             "--zenoh-port", str(port), "--summary-json", str(summary), "--client-config", str(config)],
                            cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    published = []
    try:
        # The client runs in a clean interpreter: only the zenoh package and the standard library, and the
        # configuration (endpoint and the run's credentials) the twin wrote for it.
        client = subprocess.Popen([sys.executable, "-I", str(CLIENT), "--zenoh-config", str(config), "--trace",
                                   str(trace)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        with _watch(config, published):  # what the twin publishes, as a watcher with the run's credentials sees it
            out, err = twin.communicate(timeout=120)
        client_out, client_err = client.communicate(timeout=30)
    finally:
        twin.kill()
        client.kill()
    assert client.returncode == 0, client_err
    assert twin.returncode == 0, err
    result = json.loads(summary.read_text())
    assert result["policy_timeouts"] == 0
    assert f"episode over after {result['policy_decisions']} decisions" in client_out
    assert went_well(result), result
    _check_against_the_schemas(scenario, [json.loads(line) for line in trace.read_text().splitlines()], published)


@contextlib.contextmanager
def _watch(config, into: list):
    import zenoh

    deadline = time.monotonic() + 30
    while not config.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    settings = zenoh.Config.from_file(str(config))
    settings.insert_json5("listen/endpoints", "[]")
    with zenoh.open(settings) as session:
        keep = lambda sample: into.append((str(sample.key_expr), sample.payload.to_bytes()))  # noqa: E731
        subscriber = session.declare_subscriber("twin/0/**", keep)
        yield
        subscriber.undeclare()


def _check_against_the_schemas(scenario, traced, published):
    """Every query the client got and reply it sent, and every JSON message the twin published, is valid
    under the schemas `twin protocol schema` writes."""
    import jsonschema

    from twin.scenarios.schemas import all_schemas

    schemas = all_schemas([scenario])
    # One validator a schema, made once: jsonschema.validate() checks the schema itself again at every call,
    # which over a whole episode's thousands of messages is most of this test's time.
    validators = {name: jsonschema.Draft202012Validator(schema) for name, schema in schemas.items()}
    check = lambda name, message: validators[name].validate(message)  # noqa: E731
    kinds = collections.Counter()
    for entry in traced:
        operation = entry["key"].rsplit("/", 1)[-1]
        if "message" in entry:
            check(f"{scenario}/policy-{operation}.schema.json" if operation != "terminate" else "terminate.schema.json",
                  entry["message"])
        elif operation == "step":
            check(f"{scenario}/policy-step-reply.schema.json", entry["reply"])
        else:
            check("outputs.schema.json" if operation == "init" else "report.schema.json", entry["reply"])
        kinds[operation, "message" in entry] += 1
    assert kinds["init", True] == kinds["terminate", True] == 1 and kinds["step", True] == kinds["step", False] > 0
    for key, payload in published:
        if "/can/" in key:  # raw CAN frames, not JSON (docs/can.md)
            continue
        message = json.loads(payload)
        check(f"{message['type']}.schema.json", message)
        kinds[message["type"]] += 1
    assert kinds["clock"] > 0 and kinds["values"] > 0, kinds


def test_external_policy_that_never_comes_is_a_clear_error(port, user_fmu):
    result = run_twin("run", "reaching", "--policy", "external", "--zenoh-port", str(port), "--connect-timeout", "1",
                      "--steps", "10")
    assert result.returncode == 1
    assert "participant 'policy' did not appear on twin/0/participant/policy/* within 1 s" in result.stderr
    assert "Traceback" not in result.stderr
