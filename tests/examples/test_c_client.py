"""The C clients in examples/c_client, written from docs/protocol.md with nothing but libc: built with CMake,
each keeps every rule of the conformance kit and drives a whole episode of a real twin with no policy
timeout, the reaching one bit for bit as the Python reference does, and bad input is one line."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.helpers import REPO, run_twin
from tests.transport.test_external_client import hallway_went_well, home_went_well, reaching_went_well
from twin.fmu.build import cmake

SOURCES = REPO / "examples" / "c_client"
RULES = ["joins", "init", "steps", "gap", "newest", "foreign", "malformed", "terminate", "exits"]
# What the clients may include: the C library and POSIX, nothing else (and their own headers)
LIBC = {"errno.h", "fcntl.h", "math.h", "netdb.h", "netinet/in.h", "netinet/tcp.h", "poll.h", "stdarg.h",
        "stddef.h", "stdint.h", "stdio.h", "stdlib.h", "string.h", "sys/socket.h", "time.h", "unistd.h"}


@pytest.fixture(scope="module")
def clients(tmp_path_factory) -> Path:
    """The three clients, built once for this module (about 4 s on this machine)."""
    build = tmp_path_factory.mktemp("c-client")
    for step in ([cmake(), "-S", str(SOURCES), "-B", str(build)], [cmake(), "--build", str(build)]):
        result = subprocess.run(step, capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, result.stdout + result.stderr
    return build


def test_the_clients_need_only_libc():
    for source in sorted(SOURCES.glob("*.[ch]")):
        for header in re.findall(r'#include\s*<([^>]+)>', source.read_text()):
            assert header in LIBC, f"{source.name} includes <{header}>"
        for header in re.findall(r'#include\s*"([^"]+)"', source.read_text()):
            assert (SOURCES / header).exists(), f"{source.name} includes {header}"
    cmake = (SOURCES / "CMakeLists.txt").read_text()
    assert "-Werror" in cmake and "find_package" not in cmake and "FetchContent" not in cmake


@pytest.mark.parametrize("scenario", ["reaching", "hallway", "home"])
def test_the_c_client_keeps_every_rule(clients, scenario):
    result = run_twin("protocol", "check", scenario, "--", str(clients / f"{scenario}_client"), "--wait", "0",
                      "{config}", timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    for rule in RULES:
        assert f"PASS  {rule:10}" in result.stdout
    assert "conformant: all 9 rules passed" in result.stdout


def _episode(tmp_path, port, scenario, client: list[str], *args: str) -> tuple[dict, str]:
    tmp_path.mkdir(exist_ok=True)
    summary, config = tmp_path / f"{scenario}-summary.json", tmp_path / f"{scenario}-client.json5"
    twin = subprocess.Popen([sys.executable, "-m", "twin_cli", "run", scenario, "--policy", "external",
                             "--zenoh-port", str(port), "--summary-json", str(summary), "--client-config", str(config),
                             *args], cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        # the client is started at once, as a user would: it waits for the configuration the twin writes
        player = subprocess.Popen([*client, str(config)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        out, err = twin.communicate(timeout=180)
        client_out, client_err = player.communicate(timeout=30)
    finally:
        twin.kill()
        player.kill()
    assert player.returncode == 0, client_err
    assert twin.returncode == 0, err
    result = json.loads(summary.read_text())
    assert result["policy_timeouts"] == 0 and result["foreign_messages"]["policy"] == 0, result
    assert f"episode over after {result['policy_decisions']} decisions" in client_out
    return result, client_err


@pytest.mark.parametrize("scenario, went_well", [("reaching", reaching_went_well), ("hallway", hallway_went_well),
                                                  ("home", home_went_well)])
def test_the_c_client_drives_a_whole_episode(tmp_path, port, user_fmu, clients, scenario, went_well):
    started = time.monotonic()
    result, client_err = _episode(tmp_path, port, scenario, [str(clients / f"{scenario}_client")])
    assert went_well(result), result
    assert client_err == ""
    assert time.monotonic() - started < 60


def test_the_c_reaching_client_plays_the_python_references_episode(tmp_path, port, user_fmu, clients):
    """Same decisions to the bit: the same trajectory hash as examples/external_policy.py's."""
    c, _ = _episode(tmp_path / "c", port, "reaching", [str(clients / "reaching_client")], "--steps", "300")
    python, _ = _episode(tmp_path / "py", port, "reaching",
                         [sys.executable, "-I", str(REPO / "examples" / "external_policy.py"), "--zenoh-config"],
                         "--steps", "300")
    assert c["steps"] == python["steps"] == 300
    assert c["trajectory_sha256"] == python["trajectory_sha256"]


def _one_line_error(result: subprocess.CompletedProcess, code: int, text: str):
    assert result.returncode == code, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and text in result.stderr, result.stderr


def test_bad_input_is_one_line(tmp_path, clients):
    client = str(clients / "reaching_client")
    run = lambda *args: subprocess.run([client, *args], capture_output=True, text=True, timeout=30)  # noqa: E731
    _one_line_error(run("--wait", "0", str(tmp_path / "nope.json5")), 1, "No such file or directory")
    (tmp_path / "cut.json5").write_text('{"connect": {"endpoints": ')
    _one_line_error(run("--wait", "0", str(tmp_path / "cut.json5")), 1, "is not a Zenoh client configuration")
    (tmp_path / "other.json5").write_text('{"mode": "peer"}')
    _one_line_error(run("--wait", "0", str(tmp_path / "other.json5")), 1, "needs connect.endpoints")
    (tmp_path / "tls.json5").write_text('{"connect": {"endpoints": ["tls/127.0.0.1:7447"]}}')
    _one_line_error(run("--wait", "0", str(tmp_path / "tls.json5")), 1, "speaks tcp/ only")
    _one_line_error(run("--wait", "0", "--bogus"), 2, "usage:")


def test_a_session_with_the_wrong_password_is_refused(tmp_path, clients):
    from twin.transport.session import Credentials, Gate, client_config, endpoint, free_port, open_session

    gate, where = Gate(Credentials.new()), endpoint(free_port())
    config = tmp_path / "client.json5"
    config.write_text(json.dumps(client_config([where], Credentials(gate.credentials.user, "not-the-run's"))))
    try:
        with open_session(listen=[where], gate=gate):
            result = subprocess.run([str(clients / "reaching_client"), "--wait", "0", str(config)],
                                    capture_output=True, text=True, timeout=30)
    finally:
        gate.close()
    _one_line_error(result, 1, "refused the session")
