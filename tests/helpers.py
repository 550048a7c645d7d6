"""Helpers the tests share."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def run_twin(*args: str, timeout: float = 300, check: bool = False, **kwargs) -> subprocess.CompletedProcess:
    """Runs the twin CLI in a fresh interpreter, as a user would."""
    result = subprocess.run([sys.executable, "-m", "twin_cli", *args], capture_output=True, text=True, timeout=timeout,
                            cwd=kwargs.pop("cwd", REPO), **kwargs)
    if check and result.returncode != 0:
        raise AssertionError(f"twin {' '.join(args)} failed ({result.returncode}):\n{result.stderr}")
    return result


def run_summary(folder: Path, *args: str) -> dict:
    """Runs `twin run ARGS` and returns its summary JSON."""
    out = folder / "summary.json"
    run_twin("run", *args, "--summary-json", str(out), check=True)
    return json.loads(out.read_text())
