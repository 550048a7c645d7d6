"""`twin bench` measures every scenario against its in-process baseline in the same run."""

import re

import pytest

from tests.helpers import run_twin


@pytest.mark.parametrize("scenario, rows", [("hallway", 3), ("home", 3)])
def test_bench_reports_rates_and_ratios_to_the_baseline(user_fmu, scenario, rows):
    result = run_twin("bench", scenario, "--steps", "60", check=True)
    measured = re.findall(r"^  (.+?)\s+([0-9.]+) steps/s\s+([0-9.]+)$", result.stdout, re.MULTILINE)
    assert len(measured) == rows, result.stdout
    rates = {label: float(rate) for label, rate, _ in measured}
    assert all(rate > 0 for rate in rates.values())
    baseline = rates["co-simulation in-process"]
    for _label, rate, ratio in measured:
        assert float(ratio) == pytest.approx(float(rate) / baseline, abs=0.01)
