"""Fault injection: participants in other processes killed or stopped mid-run. A run reports what happened
(misses, losses, status) in its summary, recovers from a stall within a few ticks, and ends with exit code 3
when a participant is lost, unless told to continue on its safe outputs."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from tests.helpers import REPO


def hosts_of(pid: int) -> dict[str, int]:
    """The participant host processes of the twin process `pid`, by participant name."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            command = (entry / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == pid and b"twin.transport.host" in command:
            found[command[command.index(b"--name") + 1].decode()] = int(entry.name)
    return found


class _Twin:
    """`twin -v run reaching FLAGS` in the background, its standard error read as it comes (so a test can wait
    for the run to be stepping, however slowly a loaded machine initialises it)."""

    def __init__(self, tmp_path, *flags) -> None:
        self.summary = tmp_path / "summary.json"
        self.process = subprocess.Popen([sys.executable, "-m", "twin_cli", "-v", "run", "reaching", "--summary-json",
                                         str(self.summary), *flags], cwd=REPO, stdout=subprocess.DEVNULL,
                                        stderr=subprocess.PIPE, text=True)
        self.pid, self.lines = self.process.pid, []
        self._reader = threading.Thread(target=lambda: self.lines.extend(self.process.stderr), daemon=True)
        self._reader.start()

    def wait_until_stepping(self, timeout: float = 120.0) -> None:
        deadline = time.monotonic() + timeout
        while not any("step 1 of" in line for line in self.lines):
            assert time.monotonic() < deadline and self.process.poll() is None, "".join(self.lines)
            time.sleep(0.05)

    def communicate(self, timeout: float) -> str:
        self.process.wait(timeout=timeout)
        self._reader.join(timeout=10)
        return "".join(self.lines)

    @property
    def returncode(self):
        return self.process.returncode

    def kill(self) -> None:
        self.process.kill()


def wait_for_hosts(twin, names, timeout=60.0) -> dict[str, int]:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        found = hosts_of(twin.pid)
        if set(names) <= set(found):
            return found
        time.sleep(0.05)
    raise AssertionError(f"no host processes {names} under {twin.pid}")


PLACED = {"user": "--fmu-process", "policy": "--policy-process"}


@pytest.mark.parametrize("name", ["user", "policy"])
@pytest.mark.parametrize("loss, exit_code, status", [("stop", 3, "error"), ("continue", 0, "completed")])
def test_a_killed_host_is_reported_and_stops_the_run_unless_told_to_continue(tmp_path, user_fmu, name, loss,
                                                                             exit_code, status):
    twin = _Twin(tmp_path, PLACED[name], "--steps", "3000", "--on-participant-loss", loss)
    summary = twin.summary
    try:
        host = wait_for_hosts(twin, [name])[name]
        twin.wait_until_stepping()
        time.sleep(0.5)
        os.kill(host, signal.SIGKILL)
        err = twin.communicate(timeout=120)
    finally:
        twin.kill()
    assert twin.returncode == exit_code, err
    result = json.loads(summary.read_text())
    assert result["status"] == status
    assert result["participants_lost"] == {name: "its process died: killed by SIGKILL"}
    if loss == "stop":
        assert f"twin: error: participant '{name}' was lost (its process died: killed by SIGKILL)" in err
        assert "Traceback" not in err
        assert 0 < result["steps"] < 3000 and result["error"].startswith(f"participant '{name}' was lost")
    else:
        assert result["steps"] == 3000 and result["participant_misses"][name] > 100


@pytest.mark.parametrize("seconds", [5, pytest.param(16, marks=pytest.mark.slow)])
def test_a_stalled_host_catches_up_within_a_few_ticks(tmp_path, user_fmu, seconds):
    """The user model's host in one twin and the policy's in another, stalled together for `seconds`. 5 s:
    shorter than Zenoh's 10 s lease, the host's session lives on and queries queue up for it. 16 s: past
    the lease, the master's router closes the session, and the host comes back on a new one. The 16 s run is
    paced to the wall clock (50 ticks/s), else it would end on safe outputs before the host is back."""
    paced = seconds > 10
    steps = 1800  # paced, 36 s: room after the 16 s stall even if one twin starts stepping seconds after the other
    twins = {}
    for name in PLACED:
        (tmp_path / name).mkdir()
        twins[name] = _Twin(tmp_path / name, PLACED[name], "--steps", str(steps), "--step-timeout", "1",
                            *(["--realtime"] if paced else []))
    try:
        hosts = {name: wait_for_hosts(twin, [name])[name] for name, twin in twins.items()}
        for twin in twins.values():
            twin.wait_until_stepping()
        time.sleep(0.5)
        for host in hosts.values():
            os.kill(host, signal.SIGSTOP)
        stopped = time.monotonic()
        time.sleep(seconds)
        for host in hosts.values():
            os.kill(host, signal.SIGCONT)
        continued = time.monotonic()
        stalled = continued - stopped  # the sleep may overrun on a loaded machine
        errors = {name: twin.communicate(timeout=300) for name, twin in twins.items()}
        after = time.monotonic() - continued
    finally:
        for twin in twins.values():
            twin.kill()
    assert after < 60, after
    for name, twin in twins.items():
        assert twin.returncode == 0, errors[name]
        result = json.loads(twin.summary.read_text())
        assert result["status"] == "completed" and result["steps"] == steps
        assert not result["participants_lost"]
        misses = result["participant_misses"][name]
        if paced:  # every tick of the stall missed (50 a second), and after SIGCONT only those of the reconnection:
            # its new Zenoh session took about 1 s when CI ran two workers (a host that never came back would miss
            # ~700 more)
            assert 50 * (seconds - 1) <= misses <= 50 * (stalled + 2), (name, misses, stalled)
        else:  # while it was stopped each tick waited a step timeout (1 s) and missed; after SIGCONT only a few more
            assert 1 <= misses <= seconds / 1.0 + 10, (name, misses)
        if name == "user" and paced:  # the FMU was stepped through the ticks it never heard of, on its last inputs
            assert result["counters"]["user"]["caught_up_steps"] >= 50 * (seconds - 12), result["counters"]
