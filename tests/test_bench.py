"""`twin bench` measures every scenario against its in-process baseline in the same run."""

import re

import pytest

from tests.helpers import run_twin


@pytest.mark.parametrize("scenario, rows", [("hallway", 4), ("home", 4)])
def test_bench_reports_rates_and_ratios_to_the_baseline(user_fmu, scenario, rows):
    result = run_twin("bench", scenario, "--steps", "60", check=True)
    measured = re.findall(r"^  (.+?)\s+([0-9.]+) steps/s\s+([0-9.]+)$", result.stdout, re.MULTILINE)
    assert len(measured) == rows, result.stdout
    rates = {label: float(rate) for label, rate, _ in measured}
    assert all(rate > 0 for rate in rates.values())
    assert "co-simulation in-process, --record to MCAP" in rates  # what recording costs
    baseline = rates["co-simulation in-process"]
    for _label, rate, ratio in measured:
        assert float(ratio) == pytest.approx(float(rate) / baseline, abs=0.01)


def test_bench_measures_learning_with_one_env_and_the_default(user_fmu):
    result = run_twin("bench", "reaching", "--steps", "64", "--train", "ppo", check=True)
    labels = re.findall(r"^  (.+?)\s+[0-9.]+ steps/s\s+[0-9.]+$", result.stdout, re.MULTILINE)
    assert labels[4:] == ["PPO learning, 1 env", "PPO learning, 8 envs"], result.stdout


def test_bench_refuses_an_algorithm_the_scenario_cannot_learn_with(user_fmu):
    result = run_twin("bench", "hallway", "--steps", "10", "--train", "sac")
    assert result.returncode == 1 and "--train sac: the hallway scenario learns with ppo" in result.stderr
    assert "Traceback" not in result.stderr
