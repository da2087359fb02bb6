"""Statistics for results over seeds: means with 95% bootstrap confidence intervals."""

from __future__ import annotations

import numpy as np
from scipy import stats


def mean_ci(
    samples: np.ndarray, *, level: float = 0.95, n_resamples: int = 2000, seed: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over axis 0 (the seeds) and a percentile-bootstrap confidence interval of the mean.

    ``samples`` has shape ``(n_seeds, ...)``; returns ``(mean, low, high)``, each of shape ``(...)``.
    With a single seed the interval collapses onto the mean.
    """
    samples = np.asarray(samples, dtype=float)
    if samples.ndim == 0 or samples.shape[0] == 0:
        raise ValueError("samples must have at least one seed along axis 0")
    if not 0.0 < level < 1.0:
        raise ValueError(f"level must lie in (0, 1), got {level}")
    shape = samples.shape[1:]
    flat = samples.reshape(samples.shape[0], -1)
    mean = flat.mean(axis=0)
    low, high = mean.copy(), mean.copy()
    # Where every seed gave the same value the interval is that value, and where a seed has no value
    # (NaN: a log that a run never wrote) the mean and its interval are NaN: resampling either would
    # only warn (scipy's DegenerateDataWarning).
    spread = np.all(np.isfinite(flat), axis=0) & ~np.all(flat == flat[:1], axis=0)
    if flat.shape[0] > 1 and np.any(spread):
        result = stats.bootstrap(
            (flat[:, spread],),
            np.mean,
            axis=0,
            confidence_level=level,
            n_resamples=n_resamples,
            method="percentile",
            random_state=np.random.default_rng(seed),
        )
        low[spread], high[spread] = result.confidence_interval.low, result.confidence_interval.high
    return mean.reshape(shape), low.reshape(shape), high.reshape(shape)


def wilson_interval(rate: float, n: int, *, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval (95% for ``z = 1.96``) of a rate observed over ``n`` independent trials."""
    if n < 1:
        raise ValueError(f"n must be at least 1, got {n}")
    centre = (rate + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(rate * (1 - rate) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return float(centre - half), float(centre + half)


def rate_interval(rates: np.ndarray, n_trials: int) -> tuple[float, float, float]:
    """A rate and its 95% interval: the mean over seeds with a bootstrap interval when ``rates`` holds
    several seeds, else the one seed's rate with the Wilson interval of its ``n_trials`` trials."""
    rates = np.asarray(rates, dtype=float)
    if rates.size > 1:
        mean, low, high = mean_ci(rates)
        return float(mean), float(low), float(high)
    return float(rates[0]), *wilson_interval(float(rates[0]), n_trials)
