"""Statistics over seeds: the Student-t mean of the Table 1 reports, and the interquartile mean with
a (stratified) bootstrap CI that Agarwal et al. (2021, "Deep RL at the Edge of the Statistical
Precipice") advise, for the study reports."""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

BOOTSTRAP = 2000  #: bootstrap resamples
#: the eight robot x task cells of the paper, in its order
TASK_ORDER = [
    (robot, task)
    for robot in ("wheeled", "swimmer")
    for task in ("forward", "backward", "rotate_left", "rotate_right")
]
SUCCESS = 0.9  #: a seed succeeds when it reaches this fraction of the optimal policy's displacement


def mean_ci(values) -> tuple[float, float]:
    """Mean and the half-width of its 95% confidence interval (Student t) over seeds."""
    values = np.asarray(values, dtype=float)
    if len(values) < 2:
        return float(values.mean()) if len(values) else math.nan, math.nan
    half = stats.t.ppf(0.975, len(values) - 1) * values.std(ddof=1) / math.sqrt(len(values))
    return float(values.mean()), float(half)


def iqm(values) -> float:
    values = np.asarray(values, dtype=float)
    return float(stats.trim_mean(values, 0.25)) if len(values) else math.nan


def bootstrap_iqm(groups: list[np.ndarray], rng: np.random.Generator, n: int = BOOTSTRAP):
    """95% CI of the IQM of the pooled groups, each group (task) resampled on its own (stratified)."""
    groups = [np.asarray(g, dtype=float) for g in groups if len(g)]
    if not groups:
        return math.nan, math.nan
    # The resamples drawn in the order of one resample at a time, then all their IQMs in one call.
    pooled = np.empty((n, sum(len(g) for g in groups)))
    for i in range(n):
        pooled[i] = np.concatenate([g[rng.integers(0, len(g), len(g))] for g in groups])
    draws = stats.trim_mean(pooled, 0.25, axis=1)
    low, high = np.percentile(draws, [2.5, 97.5])
    return float(low), float(high)


def wilson_interval(successes: int, n: int, z: float = 1.96) -> tuple[float, float]:
    """95% Wilson score interval of a success rate."""
    if n == 0:
        return math.nan, math.nan
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half
