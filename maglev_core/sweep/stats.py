"""Monte-Carlo statistics: per-variant summaries and paired comparisons with 95 % intervals.

* a metric: n (finite values), mean, std (n − 1), 5/50/95 % quantiles, and the 95 % confidence
  interval of the mean, mean ± t(0.975, n − 1)·std/√n;
* a flag (``stable``, ``touchdown``): the rate with its Wilson 95 % interval;
* a paired comparison (every variant ran on the same draws as the baseline): the differences
  d_k = variant_k − baseline_k over the runs where both are finite, their mean with the same
  t interval, and a plain verdict — a difference is called only when the interval excludes 0.

scipy.stats supplies t quantiles and the Wilson interval; nothing else is hand-written.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats as sps

LEVEL = 0.95


def t_interval(x: np.ndarray) -> tuple[float, float, float, float]:
    """(mean, std, low, high) of the mean of finite ``x`` at :data:`LEVEL`."""
    x = x[np.isfinite(x)]
    n = x.size
    if n == 0:
        return (math.nan,) * 4
    mean = float(np.mean(x))
    if n < 2:
        return mean, math.nan, math.nan, math.nan
    std = float(np.std(x, ddof=1))
    half = float(sps.t.ppf(0.5 + LEVEL / 2, n - 1)) * std / math.sqrt(n)
    return mean, std, mean - half, mean + half


def describe(x: np.ndarray) -> dict:
    finite = x[np.isfinite(x)]
    mean, std, lo, hi = t_interval(x)
    q = np.quantile(finite, [0.05, 0.5, 0.95]) if finite.size else [math.nan] * 3
    return {"n": int(finite.size), "mean": mean, "std": std, "q05": float(q[0]), "q50": float(q[1]),
            "q95": float(q[2]), "ci95": [lo, hi]}


def rate(flags: np.ndarray) -> dict:
    """Rate of a 0/1 column (NaN = not run) with the Wilson interval."""
    f = flags[np.isfinite(flags)]
    n, k = int(f.size), int(np.sum(f > 0.5))
    if n == 0:
        return {"n": 0, "count": 0, "rate": math.nan, "ci95": [math.nan, math.nan]}
    ci = sps.binomtest(k, n).proportion_ci(LEVEL, method="wilson")
    return {"n": n, "count": k, "rate": k / n, "ci95": [float(ci.low), float(ci.high)]}


def paired(base: np.ndarray, other: np.ndarray) -> dict:
    """Paired difference other − base over the runs where both are finite."""
    ok = np.isfinite(base) & np.isfinite(other)
    d = other[ok] - base[ok]
    mean, std, lo, hi = t_interval(d)
    return {"n": int(d.size), "mean_diff": mean, "std_diff": std, "ci95": [lo, hi], "verdict": verdict(mean, lo, hi)}


def verdict(mean: float, lo: float, hi: float) -> str:
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return "too few paired runs to tell"
    if lo > 0:
        return f"higher by {mean:.4g} (95 % CI {lo:.4g} … {hi:.4g})"
    if hi < 0:
        return f"lower by {-mean:.4g} (95 % CI {-hi:.4g} … {-lo:.4g})"
    return f"no difference distinguishable from zero (95 % CI {lo:.4g} … {hi:.4g})"
