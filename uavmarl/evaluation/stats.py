"""Every interval of the evaluation, from scipy's t-tests: the 95 % Student-t interval of a mean
(``ttest_1samp``), of a difference of means with unequal variances (Welch, ``ttest_ind(...,
equal_var=False)``), and of a paired difference (``ttest_rel``); each as the half-width of
``confidence_interval()``. The seed is the unit: each value is one run. NaNs (missing values) are
left out. No pandas, so that reading runs works in BenchMARL's venv."""
from __future__ import annotations

import math
import statistics

import numpy as np
import scipy.stats

LEVEL = 0.95


def _clean(values) -> list[float]:
    return [float(v) for v in values if not math.isnan(float(v))]


def _half(result) -> float:
    lo, hi = result.confidence_interval(LEVEL)
    return float(hi - lo) / 2


def mean_ci95(values) -> tuple[float, float]:
    """Mean and the half-width of its 95 % Student-t interval; 0 for one value or a constant
    series, NaN for none."""
    v = _clean(values)
    if not v:
        return math.nan, math.nan
    mean = statistics.fmean(v)
    if len(v) == 1 or min(v) == max(v):
        return mean, 0.0
    return mean, _half(scipy.stats.ttest_1samp(v, 0.0))


def welch_ci95(a, b) -> tuple[float, float]:
    """``mean(a) - mean(b)`` and the half-width of its 95 % Welch interval (Welch–Satterthwaite
    degrees of freedom); NaN half-width with fewer than two values on a side, 0 when both sides
    are constant."""
    a, b = _clean(a), _clean(b)
    if not a or not b:
        return math.nan, math.nan
    diff = statistics.fmean(a) - statistics.fmean(b)
    if min(len(a), len(b)) < 2:
        return diff, math.nan
    if min(a) == max(a) and min(b) == max(b):
        return diff, 0.0
    return diff, _half(scipy.stats.ttest_ind(a, b, equal_var=False))


def paired_ci95(a, b) -> tuple[float, float]:
    """``mean(a - b)`` over pairs and the half-width of its 95 % paired interval (``ttest_rel``),
    by :func:`mean_ci95`'s rules for one pair or constant differences."""
    if len(a) != len(b):
        raise ValueError(f"paired values need equal lengths, got {len(a)} and {len(b)}")
    pairs = [(x, y) for x, y in zip(map(float, a), map(float, b)) if not (math.isnan(x) or math.isnan(y))]
    d = [x - y for x, y in pairs]
    if len(d) < 2 or min(d) == max(d):
        return mean_ci95(d)
    return statistics.fmean(d), _half(scipy.stats.ttest_rel([x for x, _ in pairs], [y for _, y in pairs]))


def columns_ci95(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Column means of ``x [runs, T]`` and the half-widths of their 95 % intervals (:func:`mean_ci95`)."""
    cols = [mean_ci95(x[:, t].tolist()) for t in range(x.shape[1])]
    return np.array([c[0] for c in cols]), np.array([c[1] for c in cols])


def seeds_for_gap(a: list[float], b: list[float], gap: float) -> str:
    """The seeds per method at which a ``gap`` would separate two 95 % t-intervals of the pooled spread."""
    if min(len(a), len(b)) < 2:
        return "—"
    s = math.sqrt((statistics.variance(a) * (len(a) - 1) + statistics.variance(b) * (len(b) - 1)) / (len(a) + len(b) - 2))
    for n in range(2, 1001):
        if 2 * scipy.stats.t.ppf(0.975, n - 1) * s / math.sqrt(n) <= gap:
            return str(n)
    return "> 1000"
