"""Starts and stops participant host processes."""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile

from twin.fmu.probe import describe_death
from twin.transport.host import die_with_parent
from twin.transport.session import Credentials


class HostProcess:
    """A `python -m twin.transport.host` child serving one participant of run `run`. config_file: the user's
    Zenoh configuration; otherwise the run's credentials, handed over (with the run) on its standard input."""

    def __init__(self, name: str, twin_id: str, connect: str, config_file: str | None = None,
                 credentials: Credentials | None = None, run: str | None = None) -> None:
        self.name = name
        self._stderr = tempfile.TemporaryFile()
        command = [sys.executable, "-m", "twin.transport.host", "--twin-id", twin_id, "--name", name,
                   "--connect", connect, *(["--zenoh-config", config_file] if config_file else [])]
        self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                        stderr=self._stderr, preexec_fn=die_with_parent)
        secret = json.dumps({"credentials": credentials.to_json() if credentials else None, "run": run})
        try:
            self.process.stdin.write(secret.encode() + b"\n")
            self.process.stdin.close()
        except BrokenPipeError:
            pass  # it died at once; last_error() says why

    def running(self) -> bool:
        return self.process.poll() is None

    def death(self) -> str | None:
        """None while it runs; then how it ended (e.g. 'SIGBUS in fmi2Instantiate', 'killed by SIGKILL')."""
        if self.running():
            return None
        self._stderr.seek(0)
        return describe_death(self.process.returncode, self._stderr.read().decode("utf-8", "replace"))

    def last_error(self) -> str:
        self._stderr.seek(0)
        lines = [line for line in self._stderr.read().decode("utf-8", "replace").splitlines() if line.strip()]
        return lines[-1] if lines else f"exit code {self.process.returncode}"

    def stop(self, timeout: float = 5.0) -> None:
        """Waits for the host to exit after terminate, then makes sure it does."""
        try:
            self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.process.terminate()
            try:
                self.process.wait(timeout=2.0)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self._stderr.close()
