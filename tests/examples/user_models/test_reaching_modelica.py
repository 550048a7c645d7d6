"""examples/user_models/reaching_modelica: the reaching person in Modelica. Without a compiler (OpenModelica
does not install from the registries here): its map sends every name the reaching contract requires to a
variable the model declares, with the contract's causality, type and unit, and the behaviour its README
promises for the exported FMU is the one twin's C person and the Python person show. With `omc` on the
PATH: built by build.mos, checked with the map and played."""

from __future__ import annotations

import csv
import json
import re
import shutil
import subprocess
import tomllib
from pathlib import Path

import pytest

from tests.examples.user_models.test_reaching_python import build as build_python
from tests.helpers import REPO, run_summary, run_twin

HERE = REPO / "examples" / "user_models" / "reaching_modelica"
SOURCE = HERE / "ReachingPerson.mo"
KINDS = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean", "Enumeration": "Integer"}


def declarations() -> dict[str, dict]:
    """The model's public variables: name -> causality, type, unit (from the .mo source, before `protected`)."""
    public = SOURCE.read_text().split("protected", 1)[0]
    found = {}
    pattern = r"^\s*(parameter|input|output)\s+(Real|Integer|Boolean)\s+(\w+)\s*(\(([^)]*)\))?"
    for causality, kind, name, _, modifiers in re.findall(pattern, public, re.M):
        unit = re.search(r'unit\s*=\s*"([^"]*)"', modifiers or "")
        found[name] = {"causality": causality, "type": kind, "unit": unit.group(1) if unit else None}
    return found


def contract() -> dict:
    return json.loads(run_twin("fmu", "contract", "reaching", "--json", check=True).stdout)


def test_the_map_sends_every_required_name_to_a_declared_variable_of_its_kind():
    c = contract()
    mapping = tomllib.loads((HERE / "map.toml").read_text())["variables"]
    declared = declarations()
    problems = []
    for v in c["parameters"] + c["inputs"] + c["outputs"]:
        name = mapping.get(v["name"], v["name"])
        have = declared.get(name)
        if have is None:
            if not v["optional"]:
                problems.append(f"{v['name']}: {name} is not declared")
            continue
        if have["causality"] != v["causality"] or have["type"] != KINDS[v["type"]]:
            problems.append(f"{v['name']}: {name} is {have['causality']} {have['type']}")
        if v["type"] == "Real" and (have["unit"] or "1") != (v.get("unit") or "1"):
            problems.append(f"{v['name']}: {name} has unit {have['unit']}, the contract's is {v.get('unit')}")
    assert problems == []
    assert set(mapping) <= {v["name"] for v in c["parameters"] + c["inputs"] + c["outputs"]}
    assert len(set(mapping.values())) == len(mapping)


def timeline(csv_path: Path) -> dict:
    """What the README says an 80 s simulation with nothing touching shows, read off a twin fmu simulate CSV
    (columns by the contract's names, or by the model's own with `names`)."""
    rows = list(csv.DictReader(csv_path.open()))

    def column(row, name):
        return row.get(f"reaching.{name}", row.get(name))

    def true(text):
        return text in ("1", "True", "true")

    onsets, offsets, isi_ends, phase2 = [], [], [], None
    for previous, row in zip(rows, rows[1:]):
        was, now = true(column(previous, "target_present")), true(column(row, "target_present"))
        if now and not was:
            onsets.append(round(float(row["time"]), 2))
        if was and not now:
            offsets.append(round(float(row["time"]), 2))
        if phase2 is None and column(row, "curriculum_phase") == "2":
            phase2 = round(float(row["time"]), 2)
    isi_ends = [round(float(r["time"]), 2) for r in rows if true(column(r, "isi_end"))]
    last = rows[-1]
    return {"onsets": onsets, "offsets": offsets, "isi_ends": isi_ends[:3], "phase2": phase2,
            "presented": int(column(last, "targets_presented")), "touched": int(column(last, "targets_touched")),
            "rewards": {float(column(r, "reward")) for r in rows if column(r, "reward") is not None},
            "heights": {float(column(r, "target_y")) for r in rows}}


EXPECTED = {"onsets": [1.0 + 5 * k for k in range(16)], "offsets": [5.0 + 5 * k for k in range(16)],
            "isi_ends": [0.98, 5.98, 10.98], "phase2": 40.02, "presented": 16, "touched": 0, "rewards": {0.0},
            "heights": {0.0, 9.0}}


def test_the_readmes_timeline_is_twins_persons(user_fmu, tmp_path):
    python = build_python(REPO / "examples" / "user_models" / "reaching_python" / "reaching_person.py", tmp_path)
    for fmu, start in ((user_fmu, ["--start", "scenario=1"]), (python, [])):
        out = tmp_path / f"{fmu.stem}.csv"
        run_twin("fmu", "simulate", str(fmu), "--stop-time", "80", "--step", "0.02", *start, "--out", str(out),
                 check=True)
        seen = timeline(out)
        assert seen == EXPECTED, fmu.name
    readme = (HERE / "README.md").read_text()
    assert "t = 1, 6, 11, …, 76 s: **16 targets**" in readme and "2 from t = 40.02 s on" in readme


@pytest.mark.skipif(shutil.which("omc") is None, reason="OpenModelica (omc) is not installed: it does not "
                    "install from the package registries here (examples/user_models/reaching_modelica/README.md)")
def test_the_modelica_person_builds_fits_and_plays(tmp_path):
    for name in ("ReachingPerson.mo", "build.mos"):
        shutil.copy(HERE / name, tmp_path)
    result = subprocess.run(["omc", "build.mos"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    fmu = tmp_path / "ReachingPerson.fmu"
    assert fmu.is_file(), result.stdout + result.stderr
    check = run_twin("fmu", "check", str(fmu), "--scenario", "reaching", "--map", str(HERE / "map.toml"))
    assert check.returncode == 0, check.stdout + check.stderr
    out = tmp_path / "alone.csv"
    run_twin("fmu", "simulate", str(fmu), "--stop-time", "80", "--step", "0.02", "--out", str(out), check=True)
    assert timeline(out) == EXPECTED
    summary = run_summary(tmp_path, "reaching", "--fmu", str(fmu), "--map", str(HERE / "map.toml"), "--seed", "3")
    assert summary["targets_touched"] == summary["targets_presented"] > 50
