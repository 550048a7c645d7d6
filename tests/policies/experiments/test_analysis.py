"""The study's statistics against their textbook formulas on small hand-made numbers."""

import math

import numpy as np
import pytest

from policies.experiments.analysis import anova, mean_ci, regression, welch


def test_mean_ci_is_the_t_interval_and_one_value_has_none():
    cell = mean_ci([1.0, 2.0, 3.0, 4.0])
    half = 3.182446305284263 * np.std([1, 2, 3, 4], ddof=1) / 2  # t(0.975, 3) · s / √4
    assert cell["mean"] == 2.5 and cell["ci"] == pytest.approx([2.5 - half, 2.5 + half])
    assert mean_ci([7.0]) == {"n": 1, "mean": 7.0, "sd": None, "ci": None}
    assert mean_ci([None])["mean"] is None


def test_regression_slope_interval_and_r2():
    x = np.array([0, 0, 50, 50, 100, 100], dtype=float)
    y = np.array([-5.0, -6.0, 0.5, -0.5, 6.0, 5.0])
    fit = regression(x, y)
    b, a = np.polyfit(x, y, 1)
    residuals = y - (a + b * x)
    r2 = 1 - residuals @ residuals / ((y - y.mean()) @ (y - y.mean()))
    se = math.sqrt(residuals @ residuals / 4 / ((x - x.mean()) @ (x - x.mean())))
    assert fit["slope"] == pytest.approx(b) and fit["intercept"] == pytest.approx(a)
    assert fit["r2"] == pytest.approx(r2)
    assert fit["slope_ci"] == pytest.approx([b - 2.7764451051977987 * se, b + 2.7764451051977987 * se])
    assert fit["f"] == pytest.approx(r2 / (1 - r2) * 4) and fit["df"] == [1, 4]
    assert regression([50, 50, 50], [1, 2, 3]) is None and regression([0, 100], [1, 2]) is None


def test_anova_is_between_over_within_mean_squares():
    groups = {0.0: [1.0, 2.0, 3.0], 0.5: [4.0, 5.0, 6.0], 1.0: [8.0, 9.0, 10.0]}
    values = np.concatenate(list(groups.values()))
    between = sum(3 * (np.mean(g) - values.mean()) ** 2 for g in groups.values()) / 2
    within = sum(((np.array(g) - np.mean(g)) ** 2).sum() for g in groups.values()) / 6
    result = anova(groups)
    assert result["f"] == pytest.approx(between / within) and result["df"] == [2, 6]
    assert anova({0.0: [1.0], 1.0: [2.0]}) is None


def test_welch_one_sided():
    a, b = [1.0, 2.0, 3.0], [4.0, 6.0, 8.0, 10.0]
    va, vb = np.var(a, ddof=1) / 3, np.var(b, ddof=1) / 4
    t = (np.mean(a) - np.mean(b)) / math.sqrt(va + vb)
    less = welch(a, b, "less")
    assert less["t"] == pytest.approx(t)
    assert less["df"] == pytest.approx((va + vb) ** 2 / (va ** 2 / 2 + vb ** 2 / 3))
    assert less["p"] < 0.05 < welch(a, b, "greater")["p"]
    assert welch([1.0], b, "less") is None
