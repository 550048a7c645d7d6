"""Starts and stops participant host processes."""

from __future__ import annotations

import subprocess
import sys
import tempfile

from twin.transport.host import die_with_parent


class HostProcess:
    """A `python -m twin.transport.host` child serving one participant."""

    def __init__(self, name: str, twin_id: str, connect: str) -> None:
        self.name = name
        self._stderr = tempfile.TemporaryFile()
        self.process = subprocess.Popen(
            [sys.executable, "-m", "twin.transport.host", "--twin-id", twin_id, "--name", name, "--connect", connect],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=self._stderr, preexec_fn=die_with_parent)

    def running(self) -> bool:
        return self.process.poll() is None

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
