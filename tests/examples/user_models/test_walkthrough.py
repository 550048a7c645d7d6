"""docs/user-models.md walks a newcomer from an empty folder to their own user model playing reaching: its
model (the page's Python block) builds with the page's command, fits the contract with the page's output and
plays the episode the page reports; and what the page says of pythonfmu's quirks holds for pythonfmu as
installed: without the fixes, FMPy's validation counts 10 problems, the contract 7 (the units), and with the
units alone the run is the fixed FMU's."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.examples.user_models.test_reaching_python import SOURCE, build
from tests.helpers import REPO, run_summary, run_twin

pytest.importorskip("pythonfmu")

PAGE = REPO / "docs" / "user-models.md"


@pytest.mark.slow
def test_the_pages_model_builds_fits_and_plays(tmp_path):
    text = PAGE.read_text()
    blocks = [b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "class MyPerson(Fmi2Slave)" in b]
    assert len(blocks) == 1
    (tmp_path / "my_person.py").write_text(blocks[0])
    assert "pythonfmu build -f my_person.py -d build/" in text
    result = subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", "my_person.py", "-d", "build/"],
                            cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    check = run_twin("fmu", "check", "build/MyPerson.fmu", "--scenario", "reaching", cwd=tmp_path)
    assert check.returncode == 0
    line = "build/MyPerson.fmu: 0 problems against the reaching contract; optional, not in it: scenario"
    assert line in check.stdout + check.stderr and line in text
    assert run_twin("fmu", "validate", "build/MyPerson.fmu", cwd=tmp_path).returncode == 0
    summary = run_summary(tmp_path, "reaching", "--fmu", str(tmp_path / "build" / "MyPerson.fmu"), "--seed", "3")
    assert (summary["targets_touched"], summary["targets_presented"]) == (67, 67)
    assert f"episode return {summary['episode_return']:.3f}" in text.replace("\n", " ")


def _variant(tmp_path: Path, name: str, units: bool) -> Path:
    """The worked example without pythonfmu's fixes: no variability or initial on inputs and outputs, no
    InitialUnknowns, and with or without units."""
    source = SOURCE.read_text()
    edits = [("self._register(kind(name, causality=causality, variability=variability, initial=initial,\n"
              "                                description=description), unit)",
              "self._register(kind(name, causality=causality, description=description), unit)"),
             ('        if outputs is not None:\n            initial = SubElement(structure, "InitialUnknowns")',
              '        if False:\n            initial = SubElement(structure, "InitialUnknowns")')]
    if not units:
        edits.append(('                real.set("unit", unit or "1")', "                pass"))
    for old, new in edits:
        assert old in source, f"the worked example no longer has {old!r}"
        source = source.replace(old, new)
    folder = tmp_path / name
    folder.mkdir()
    (folder / "reaching_person.py").write_text(source)
    return build(folder / "reaching_person.py", folder)


@pytest.mark.slow
def test_what_the_page_says_of_pythonfmus_quirks(tmp_path):
    raw = _variant(tmp_path, "raw", units=False)
    validate_raw = run_twin("fmu", "validate", str(raw))
    assert "10 problems" in validate_raw.stdout + validate_raw.stderr
    check = run_twin("fmu", "check", str(raw), "--scenario", "reaching")
    assert check.returncode == 7
    assert "reaching.hand_x: unit is none, the contract's is su" in check.stdout + check.stderr
    refused = run_twin("run", "reaching", "--fmu", str(raw), "--steps", "10")
    assert refused.returncode != 0 and "does not fit the reaching contract, 7 problems" in refused.stderr
    with_units = _variant(tmp_path, "units", units=True)
    validate = run_twin("fmu", "validate", str(with_units))
    assert validate.returncode == 10
    said = validate.stdout + validate.stderr
    assert 'is of type Boolean and must have variability != "continuous"' in said
    assert "ModelStructure/InitialUnknowns does not contain the expected set" in said
    assert run_twin("fmu", "check", str(with_units), "--scenario", "reaching").returncode == 0
    args = ("reaching", "--steps", "1200", "--seed", "7", "--p-right", "0.8")
    for name in ("fixed", "quirky"):
        (tmp_path / name).mkdir()
    fixed = run_summary(tmp_path / "fixed", *args, "--fmu", str(build(SOURCE, tmp_path / "fixed")))
    quirky = run_summary(tmp_path / "quirky", *args, "--fmu", str(with_units))
    assert quirky["trajectory_sha256"] == fixed["trajectory_sha256"]
    text = PAGE.read_text().replace("\n", " ")
    assert "fails `twin fmu validate` (10 problems)" in text and "reports 7 problems" in text
