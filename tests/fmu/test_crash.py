"""An FMU whose binary crashes the process that loads it (a truncated library: SIGBUS) ends a run with one
line naming the FMU, the signal and where, wherever it runs; this process is never the one that dies."""

from __future__ import annotations

import shutil
import zipfile

import pytest

from tests.helpers import run_twin
from twin.fmu.probe import crash_site, describe_death


@pytest.fixture(scope="module")
def truncated_fmu(tmp_path_factory, user_fmu):
    """The UserBehaviour FMU with its shared library cut to a third: loading it maps pages past its end."""
    folder = tmp_path_factory.mktemp("truncated")
    path = folder / "Truncated.fmu"
    with zipfile.ZipFile(user_fmu) as source, zipfile.ZipFile(path, "w") as target:
        for item in source.infolist():
            data = source.read(item)
            if item.filename.endswith(".so"):
                data = data[:len(data) // 3]
            target.writestr(item, data)
    return path


@pytest.mark.parametrize("args, says", [
    (["fmu", "simulate"], "Truncated.fmu failed when probed in a child process: SIGBUS while loading the binary"),
    (["run", "reaching", "--steps", "10", "--fmu"],
     "Truncated.fmu failed when probed in a child process: SIGBUS while loading the binary"),
    (["run", "reaching", "--steps", "10", "--fmu-process", "--fmu"],
     "participant 'user' died in init: SIGBUS while loading the binary"),
])
def test_a_crashing_fmu_is_a_one_line_error(tmp_path, truncated_fmu, args, says):
    result = run_twin(*args, str(truncated_fmu), cwd=tmp_path)
    assert result.returncode == 1, result.stderr
    assert result.stderr.strip().splitlines()[-1] == f"twin: error: {says}"
    assert "Traceback" not in result.stderr and "Fatal Python error" not in result.stderr


def test_a_good_fmu_passes_the_probe(tmp_path, user_fmu):
    copy = tmp_path / "Copy.fmu"
    shutil.copyfile(user_fmu, copy)
    result = run_twin("run", "reaching", "--steps", "20", "--fmu", str(copy), cwd=tmp_path)
    assert result.returncode == 0 and "targets touched" in result.stdout, result.stderr


def test_the_call_a_process_died_in_is_read_from_its_faulthandler_traceback():
    trace = ('Fatal Python error: Segmentation fault\n\nCurrent thread 0x1 (most recent call first):\n'
             '  File "/x/fmpy/fmi2.py", line 700 in doStep\n'
             '  File "/x/twin/fmu/participant.py", line 160 in <lambda>\n')
    assert crash_site(trace) == "in fmi2DoStep"
    assert describe_death(-11, trace) == "SIGSEGV in fmi2DoStep"
    assert describe_death(-9, "") == "killed by SIGKILL"
    assert describe_death(1, "twin: error: no such variable\n") == "no such variable"
