"""`twin report` writes docs/results.md and its figures from the numbers of its runs."""

import json
import shutil

from tests.helpers import REPO, run_twin


def test_the_report_renders_from_its_numbers(tmp_path):
    runs = tmp_path / "runs"
    runs.mkdir()
    shutil.copyfile(REPO / "docs" / "results" / "report.json", runs / "report.json")
    out = tmp_path / "docs" / "results.md"
    run_twin("report", "--render-only", "--runs", str(runs), "--out", str(out), check=True)
    text = out.read_text()
    results = json.loads((runs / "report.json").read_text())
    for name, run in results["runs"].items():
        assert f"| {name} | {run['scenario']} |" in text and f"| {run['trained_steps']} |" in text
    for section in ("## Reaching: anticipatory centering", "## Home assistant", "## Hallway", "## Intent recognition"):
        assert section in text
    for figure in ("reaching-centering", "home-completion", "reaching-learning-curves"):
        assert (out.parent / "results" / f"{figure}.png").stat().st_size > 10_000
        assert f"](results/{figure}.png)" in text
    # the observations are worked out from the numbers: the first reaching agent's touches
    first = next(n for n in results["reaching"] if n in results["runs"])
    assert f"- {first}: touches {results['reaching'][first]['0.5']['targets_touched']:.1f} targets" in text


STOPPABLE = """
import sys, time
from pathlib import Path
from policies.agents.report import _parallel

def job(folder, name):
    (folder / f"{name}.started").touch()
    try:
        time.sleep(60)
    finally:
        (folder / f"{name}.saved").touch()

if __name__ == "__main__":
    folder = Path(sys.argv[1])
    _parallel(2, [(n, job, (folder, n)) for n in "abcd"], "jobs")
"""


def test_ctrl_c_stops_the_running_jobs_once_and_drops_the_queued_ones(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    script = tmp_path / "stoppable.py"
    script.write_text(STOPPABLE)
    process = subprocess.Popen([sys.executable, str(script), str(tmp_path)], cwd=REPO, start_new_session=True,
                               stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while len(list(tmp_path.glob("*.started"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    os.killpg(process.pid, signal.SIGINT)  # as a terminal's Ctrl-C: the whole process group
    _, stderr = process.communicate(timeout=30)
    assert process.returncode != 0 and "KeyboardInterrupt" in stderr
    started = sorted(p.stem for p in tmp_path.glob("*.started"))
    assert started == ["a", "b"] and sorted(p.stem for p in tmp_path.glob("*.saved")) == started
