"""Bad input ends in one line naming the problem and a non-zero exit, never a traceback."""

import json
import socket
import zipfile

import pytest

from tests.helpers import run_twin


def one_line_error(result, *fragments):
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr
    for fragment in fragments:
        assert fragment in lines[0]


@pytest.mark.parametrize("args, fragments", [
    (["run", "hallway42"], ["invalid choice: 'hallway42'"]),
    (["run", "reaching", "--p-right", "1.5"], ["--p-right", "within [0, 1]", "1.5"]),
    (["run", "reaching", "--steps", "-3"], ["--steps", "must be positive"]),
    (["run", "reaching", "--steps", "many"], ["--steps", "whole number"]),
    (["run", "reaching", "--seed", "-1"], ["--seed", "must be zero or more"]),
    (["run", "reaching", "--zenoh-port", "70000"], ["--zenoh-port", "1-65535"]),
    (["run", "reaching", "--policy", "clever"], ["expected scripted, random, external, service:NAME", "got 'clever'"]),
    (["run", "reaching", "--policy", "external", "--policy-process"], ["drop --policy-process"]),
    (["run", "reaching", "--fmu", "/nonexistent/User.fmu"], ["FMU not found: /nonexistent/User.fmu"]),
    (["fmu", "build", "Nope"], ["no FMU sources named 'Nope'"]),
    (["bench", "reaching", "--steps", "0"], ["--steps", "must be positive"]),
])
def test_bad_arguments(args, fragments, user_fmu):
    one_line_error(run_twin(*args), *fragments)


def test_an_fmu_that_is_not_a_zip(tmp_path):
    fake = tmp_path / "fake.fmu"
    fake.write_bytes(b"garbage")
    one_line_error(run_twin("run", "reaching", "--fmu", str(fake)), "not an FMU")


def test_an_fmu_with_a_broken_binary(tmp_path, user_fmu):
    broken = tmp_path / "broken.fmu"
    with zipfile.ZipFile(user_fmu) as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            dst.writestr(item, b"\x7fELF not really" if item.filename.endswith(".so") else data)
    one_line_error(run_twin("run", "reaching", "--fmu", str(broken)), "cannot load the FMU binary")


def test_an_fmu_without_a_binary(tmp_path, user_fmu):
    sourceless = tmp_path / "nobinary.fmu"
    with zipfile.ZipFile(user_fmu) as src, zipfile.ZipFile(sourceless, "w") as dst:
        for item in src.infolist():
            if not item.filename.startswith("binaries/"):
                dst.writestr(item, src.read(item.filename))
    one_line_error(run_twin("run", "reaching", "--fmu", str(sourceless)), "cannot load the FMU binary")


def test_an_fmu_of_another_kind(oscillator_fmu):
    # Refused by the reaching contract (twin fmu check), no longer by the first start value the FMU lacks.
    one_line_error(run_twin("run", "reaching", "--fmu", str(oscillator_fmu)),
                   "Oscillator.fmu does not fit the reaching contract, 19 problems: seed: missing (an Integer "
                   "parameter); reaching.episode_steps: missing")


def test_zenoh_port_in_use(port, user_fmu):
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", port))
        busy.listen()
        one_line_error(run_twin("run", "reaching", "--fmu-process", "--zenoh-port", str(port), "--steps", "10"),
                       f"tcp/127.0.0.1:{port} is already in use", "--zenoh-port")


def test_help_lists_the_commands():
    result = run_twin("--help")
    assert result.returncode == 0
    for command in ("run", "fmu", "bench"):
        assert command in result.stdout


def test_a_run_that_fails_before_it_starts_still_writes_its_summary(tmp_path, user_fmu):
    summary = tmp_path / "summary.json"
    summary.write_text('{"status": "completed", "from": "an older run"}')
    result = run_twin("run", "reaching", "--fmu", str(tmp_path / "missing.fmu"), "--summary-json", str(summary))
    assert result.returncode == 1 and "Traceback" not in result.stderr
    written = json.loads(summary.read_text())
    assert written["status"] == "error" and "missing.fmu" in written["error"] and written["steps"] == 0


@pytest.mark.parametrize("args", [["run", "reaching", "--twin-id", "a*b"], ["run", "reaching", "--twin-id", ""],
                                  ["policy", "serve", "x", "--name", "two words"]])
def test_names_that_go_into_zenoh_keys_are_checked(args):
    result = run_twin(*args)
    assert result.returncode == 2 and "letters, digits, - and _ only" in result.stderr
