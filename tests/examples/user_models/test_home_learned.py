"""examples/user_models/home_learned: a small network fitted on recorded home episodes, exported with
pythonfmu by the command its README gives, fits the home contract, passes FMPy's validation and plays a
home episode as the person; its fit script reads twin's own recordings and reports its held-out fit."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.helpers import REPO, run_summary, run_twin

pytest.importorskip("pythonfmu")

HERE = REPO / "examples" / "user_models" / "home_learned"
FILES = ["encoding.py", "weights.npz", "home-contract.json"]


@pytest.fixture(scope="module")
def person(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("home-learned")
    result = subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", "learned_person.py", "-d", str(out),
                             *FILES], capture_output=True, text=True, timeout=120, cwd=HERE)
    assert result.returncode == 0, result.stdout + result.stderr
    return out / "LearnedHomePerson.fmu"


def test_the_readme_gives_the_build_command_the_tests_use():
    assert f"pythonfmu build -f learned_person.py -d build/ {' '.join(FILES)}" in (HERE / "README.md").read_text()


def test_the_shipped_contract_is_the_home_contract():
    result = run_twin("fmu", "contract", "home", "--json", check=True)
    assert json.loads(result.stdout) == json.loads((HERE / "home-contract.json").read_text())


def test_it_fits_the_home_contract_and_fmpys_validation(person):
    check = run_twin("fmu", "check", str(person), "--scenario", "home")
    assert check.returncode == 0, check.stdout + check.stderr
    assert "LearnedHomePerson.fmu: 0 problems against the home contract" in check.stdout + check.stderr
    validate = run_twin("fmu", "validate", str(person))
    assert validate.returncode == 0, validate.stdout + validate.stderr


@pytest.mark.slow
def test_it_plays_a_home_episode_as_a_person_would(person, tmp_path):
    """Not the C person's trajectory (it is a fitted model with its own random draws), but a person: it asks
    for tasks, its feedback reaches the robot at about moderate sparsity's rate (the recordings': 1 - 0.6 of
    the steps with a request), the robot completes some tasks, and the same seed plays the same episode."""
    summary = run_summary(tmp_path, "home", "--seed", "3", "--fmu", str(person))
    assert summary["status"] == "completed" and summary["steps"] == 3000
    assert sum(summary["tasks_requested"].values()) >= 1
    assert sum(summary["tasks_completed"].values()) >= 1
    assert 0.2 <= summary["feedback_fraction"] <= 0.6, summary["feedback_fraction"]
    (tmp_path / "again").mkdir()
    again = run_summary(tmp_path / "again", "home", "--seed", "3", "--fmu", str(person))
    assert again["trajectory_sha256"] == summary["trajectory_sha256"]


def test_the_fit_reports_a_held_out_error_that_beats_its_baselines():
    """fit.json, as fit.py wrote it with the shipped weights: the held-out one-step error of the signals is
    below both baselines', and the modality flags' log-loss below the base rate's."""
    fit = json.loads((HERE / "fit.json").read_text())
    held = fit["held_out"]
    signals = held["signals_rmse_over_sd"]
    assert signals["network"] < signals["training_mean"] and signals["network"] < signals["persistence"]
    for flag in ("speech_missing", "face_missing", "semantic_missing", "request_active"):
        assert held["flags"][flag]["log_loss"] < held["flags"][flag]["base_rate_log_loss"], flag
    assert set(fit["recordings"]["train"]).isdisjoint(fit["recordings"]["held_out"])


@pytest.mark.slow
def test_the_fit_script_learns_from_twins_recordings(tmp_path):
    """fit.py end to end on two short recordings (one to train on, one held out): it reads them, trains and
    writes weights an FMU can use; bad input is one line."""
    for seed in (0, 1):
        run_twin("run", "home", "--seed", str(seed), "--steps", "300", "--record", str(tmp_path / f"home-{seed}.mcap"),
                 check=True)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), str(HERE)])}
    fit = subprocess.run([sys.executable, str(HERE / "fit.py"), str(tmp_path / "home-0.mcap"),
                          str(tmp_path / "home-1.mcap"), "--held-out", "1", "--epochs", "2", "--out",
                          str(tmp_path / "fitted")], capture_output=True, text=True, timeout=300, env=env)
    assert fit.returncode == 0, fit.stderr
    report = json.loads((tmp_path / "fitted" / "fit.json").read_text())
    assert report["steps"] == {"train": 300, "held_out": 300}
    assert report["recordings"] == {"train": ["home-0.mcap"], "held_out": ["home-1.mcap"]}
    bad = subprocess.run([sys.executable, str(HERE / "fit.py"), str(tmp_path / "home-0.mcap"), "--held-out", "1"],
                         capture_output=True, text=True, timeout=120, env=env)
    assert bad.returncode == 1 and len(bad.stderr.strip().splitlines()) == 1 and "Traceback" not in bad.stderr
    missing = subprocess.run([sys.executable, str(HERE / "fit.py"), str(tmp_path / "nothing.mcap"),
                              str(tmp_path / "home-0.mcap")], capture_output=True, text=True, timeout=120, env=env)
    assert missing.returncode == 1 and len(missing.stderr.strip().splitlines()) == 1, missing.stderr
