"""Probing an FMU nobody here built, in a child process, before this process loads it.

An FMU's binary is native code: a truncated or broken one can kill the process
that loads it (SIGBUS, SIGSEGV) with no message at all. probe() loads,
instantiates and initialises it in a child process first, so that such an FMU
ends a run with one line naming the FMU, the signal and the FMI call, while
this process is still standing. The child reports the call it died in through
Python's faulthandler, whose traceback names FMPy's wrapper of that call.

    python -m twin.fmu.probe FILE.fmu [START_JSON]
"""

from __future__ import annotations

import faulthandler
import json
import re
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

from twin.clock import Clock
from twin.errors import TwinError

# FMPy's method names -> the FMI 2.0 functions they call (its fmi2*/fmi3* wrappers name themselves)
_CALLS = {"instantiate": "fmi2Instantiate", "setupExperiment": "fmi2SetupExperiment",
          "enterInitializationMode": "fmi2EnterInitializationMode",
          "exitInitializationMode": "fmi2ExitInitializationMode", "doStep": "fmi2DoStep",
          "terminate": "fmi2Terminate", "freeInstance": "fmi2FreeInstance", "getReal": "fmi2GetReal",
          "getInteger": "fmi2GetInteger", "getBoolean": "fmi2GetBoolean", "setReal": "fmi2SetReal",
          "setInteger": "fmi2SetInteger", "setBoolean": "fmi2SetBoolean"}


def crash_site(stderr: str) -> str:
    """Where a faulthandler traceback died: 'in fmi2DoStep', or 'while loading the binary' before any call."""
    methods = re.findall(r'File ".*fmpy[^"]*", line \d+ in (\w+)', stderr)  # the innermost first
    for method in methods:
        if method.startswith(("fmi2", "fmi3")) and method[4:5].isupper():
            return f"in {method}"
    for method in reversed(methods):
        if method in _CALLS:
            return f"in {_CALLS[method]}"
    return "while loading the binary"


def describe_death(returncode: int, stderr: str) -> str:
    """How a process that ran an FMU ended: 'SIGBUS in fmi2Instantiate', 'killed by SIGKILL', or the last line
    it printed."""
    if returncode < 0:
        try:
            name = signal.Signals(-returncode).name
        except ValueError:
            name = f"signal {-returncode}"
        return f"{name} {crash_site(stderr)}" if "Fatal Python error" in stderr else f"killed by {name}"
    lines = [line for line in stderr.splitlines() if line.strip()]
    return lines[-1].removeprefix("twin: error: ") if lines else f"exit code {returncode}"


def probe(path: str | Path, start: dict[str, Any] | None = None, timeout: float = 60.0) -> None:
    """Raises TwinError (one line) when the FMU cannot be loaded, instantiated and initialised in a child."""
    path = Path(path)
    try:
        child = subprocess.run([sys.executable, "-m", "twin.fmu.probe", str(path), json.dumps(start or {})],
                               capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise TwinError(f"{path.name} did not instantiate and initialise within {timeout:g} s") from None
    if child.returncode != 0:
        raise TwinError(f"{path.name} failed when probed in a child process: "
                        f"{describe_death(child.returncode, child.stderr)}")


def main(argv: list[str]) -> int:
    from twin.fmu.participant import FmuParticipant

    faulthandler.enable()
    participant = None
    try:
        participant = FmuParticipant("probe", argv[0], json.loads(argv[1]) if len(argv) > 1 else {})
        participant.initialize(Clock.from_seconds(0.01))
    except TwinError as error:
        print(f"twin: error: {error}", file=sys.stderr)
        return 1
    finally:
        if participant is not None:
            participant.terminate()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
