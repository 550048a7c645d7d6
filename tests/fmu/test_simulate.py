"""`twin fmu simulate` runs any FMI 2.0 FMU through the master: checked on the Oscillator's closed form."""

import csv
import json
import math

import pytest

from tests.helpers import run_twin


def exact(t, m=1.0, k=4 * math.pi ** 2, c=0.5, x0=1.0, v0=0.0):
    """Underdamped m x'' + c x' + k x = 0."""
    omega = math.sqrt(k / m)
    zeta = c / (2 * math.sqrt(k * m))
    wd = omega * math.sqrt(1 - zeta ** 2)
    a, b = x0, (v0 + zeta * omega * x0) / wd
    return math.exp(-zeta * omega * t) * (a * math.cos(wd * t) + b * math.sin(wd * t))


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_oscillator_matches_its_closed_form(oscillator_fmu, tmp_path):
    out = tmp_path / "osc.csv"
    result = run_twin("fmu", "simulate", str(oscillator_fmu), "--stop-time", "3", "--step", "0.01",
                      "--start", "damping=0.3", "--start", "x0=0.5", "--start", "v0=1.0", "--out", str(out), check=True)
    assert result.stdout.strip() == str(out)
    rows = read(out)
    assert len(rows) == 301
    assert list(rows[0]) == ["time", "x", "v", "a", "substeps"]
    for n, row in enumerate(rows):
        assert float(row["time"]) == n * 10_000_000 / 1e9  # integer ticks, never a running sum
        assert float(row["x"]) == pytest.approx(exact(float(row["time"]), c=0.3, x0=0.5, v0=1.0), abs=1e-9)
    assert int(rows[-1]["substeps"]) == 3000
    metadata = json.loads(out.with_suffix(".csv.json").read_text())
    assert metadata["start_values"] == {"damping": 0.3, "x0": 0.5, "v0": 1.0}
    assert metadata["units"]["x"] == "m" and metadata["steps"] == 300


def test_defaults_come_from_the_default_experiment(oscillator_fmu, tmp_path):
    out = tmp_path / "default.csv"
    run_twin("fmu", "simulate", str(oscillator_fmu), "--out", str(out), check=True)
    rows = read(out)
    assert float(rows[-1]["time"]) == pytest.approx(5.0) and len(rows) == 501
    assert float(rows[-1]["x"]) == pytest.approx(exact(5.0), abs=1e-9)


def test_user_behaviour_simulates_alone(user_fmu, tmp_path):
    out = tmp_path / "user.csv"
    run_twin("fmu", "simulate", str(user_fmu), "--stop-time", "10", "--start", "reaching.p_right=1", "--out", str(out),
             check=True)
    rows = read(out)
    assert len(rows) == 501 and int(rows[-1]["reaching.step_count"]) == 500


@pytest.mark.parametrize("args, message", [
    (["--start", "damp=1"], "has no variable 'damp'"),
    (["--start", "mass"], "expects NAME=VALUE"),
    (["--start", "mass=heavy"], "'heavy' is not a valid Real"),
    (["--start", "x=1"], "'x' is an output"),
    (["--stop-time", "1.005", "--step", "0.01"], "not a whole number"),
    (["--step", "-1"], "--step"),
])
def test_bad_arguments_give_one_line(oscillator_fmu, tmp_path, args, message):
    result = run_twin("fmu", "simulate", str(oscillator_fmu), "--out", str(tmp_path / "x.csv"), *args)
    assert result.returncode != 0
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


def test_an_fmu_error_ends_the_run_with_its_message(user_fmu, tmp_path):
    result = run_twin("fmu", "simulate", str(user_fmu), "--step", "0.03", "--stop-time", "0.9",
                      "--out", str(tmp_path / "x.csv"))
    assert result.returncode == 1
    assert "fmi2DoStep" in result.stderr and "not a whole number of control periods" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
