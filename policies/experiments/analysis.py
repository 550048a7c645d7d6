"""The statistics the studies report, on per-run numbers: means with t intervals, the linear regression
with its slope interval and R², the one-way ANOVA, Welch's t-test (scipy.stats underneath)."""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import stats


def mean_ci(values, level: float = 0.95) -> dict[str, Any]:
    """Mean and its t interval; one value gives no interval (None), never a made-up one."""
    x = np.asarray([v for v in values if v is not None and np.isfinite(v)], dtype=float)
    if len(x) == 0:
        return {"n": 0, "mean": None, "sd": None, "ci": None}
    if len(x) == 1:
        return {"n": 1, "mean": float(x[0]), "sd": None, "ci": None}
    sem = x.std(ddof=1) / np.sqrt(len(x))
    half = float(stats.t.ppf(0.5 + level / 2, len(x) - 1) * sem)
    return {"n": int(len(x)), "mean": float(x.mean()), "sd": float(x.std(ddof=1)),
            "ci": [float(x.mean()) - half, float(x.mean()) + half]}


def regression(x, y, level: float = 0.95) -> dict[str, Any] | None:
    """Least squares y = a + b·x (the study's final hand x against P(x = +9) in %): b, its interval, a, R²,
    F(1, n − 2) and its p-value. None with fewer than 3 points or a single x."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(x) < 3 or np.ptp(x) == 0:
        return None
    fit = stats.linregress(x, y)
    n = len(x)
    half = float(stats.t.ppf(0.5 + level / 2, n - 2) * fit.stderr)
    r2 = float(fit.rvalue ** 2)
    f = r2 / (1 - r2) * (n - 2) if r2 < 1 else float("inf")
    return {"n": n, "slope": float(fit.slope), "slope_ci": [float(fit.slope) - half, float(fit.slope) + half],
            "intercept": float(fit.intercept), "r2": r2, "f": float(f), "df": [1, n - 2],
            "p": float(fit.pvalue)}


def anova(groups: dict[Any, list[float]]) -> dict[str, Any] | None:
    """One-way ANOVA across the groups (the study's frequency conditions as a factor): F(k − 1, n − k) and
    its p-value. None unless there are two groups and more values than groups."""
    samples = [np.asarray(v, dtype=float) for v in groups.values() if len(v)]
    n, k = sum(len(s) for s in samples), len(samples)
    if k < 2 or n <= k:
        return None
    result = stats.f_oneway(*samples)
    return {"f": float(result.statistic), "df": [k - 1, n - k], "p": float(result.pvalue)}


def welch(a, b, alternative: str) -> dict[str, Any] | None:
    """Welch's t-test of a against b ('less': mean a < mean b; 'greater'), as the study's independent-sample
    tests (R's t.test default). None with fewer than two values on a side."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(a) < 2 or len(b) < 2:
        return None
    result = stats.ttest_ind(a, b, equal_var=False, alternative=alternative)
    va, vb = a.var(ddof=1) / len(a), b.var(ddof=1) / len(b)
    df = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1)) if va + vb > 0 else float("nan")
    return {"t": float(result.statistic), "df": float(df), "p": float(result.pvalue), "alternative": alternative,
            "mean_a": float(a.mean()), "mean_b": float(b.mean())}
