"""Statistics of results over training seeds and evaluation episodes, shared by every Part.

The training seed is the unit of replication (Henderson et al. 2018; Colas et al. 2018; Agarwal et al.
2021): a learned agent's rate or score is reported with an interval over its seeds, never over its
episodes pooled as if they were independent. Each interval is an :class:`Interval`, which says its
method, its level and its n, and whose bounds lie inside the quantity's range.

- :func:`seed_interval`: one value per seed, a Student t interval of their mean.
- :func:`crossed_interval`: outcomes of several seeds on the *same* evaluation layouts (a seed x
  layout table), a two-way random-effects interval of the grand mean: the seed's variance and the
  layout's both count, and neither is counted twice.
- :func:`difference_interval`: A minus B where both play the same layouts (paired by layout), each
  with one or more seeds: a fixed controller is B with one row.
- :func:`wilson_interval` / :func:`episode_interval`: where episodes are the only randomness (a fixed
  controller, or one trained policy described as that policy).
- :func:`seeds_needed`: how many seeds a t-test would need to detect an effect (a power analysis).

Why t-based intervals and not a bootstrap over seeds: a percentile bootstrap of the mean of 3 values
returns about their range, which covers the true mean in about 3 experiments in 4 (the coverage test
in ``tests/test_stats.py`` measures every method here at 3, 5 and 10 seeds by simulation).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy import stats

#: the level of every interval the book reports
LEVEL = 0.95


@dataclass(frozen=True)
class Interval:
    """An estimate and its confidence interval, with what made it.

    ``per_seed`` holds the per-seed values where the interval is over seeds; ``n_episodes`` the number
    of episodes (or layouts) per seed where there are any. A method that cannot give an interval (one
    seed for an interval over seeds) gives NaN bounds and says so in ``method``.
    """

    estimate: float
    low: float
    high: float
    method: str
    n_seeds: int
    n_episodes: int | None = None
    per_seed: tuple[float, ...] = field(default=())
    level: float = LEVEL

    @property
    def defined(self) -> bool:
        """Whether both bounds exist (not NaN)."""
        return bool(np.isfinite(self.low) and np.isfinite(self.high))

    def as_dict(self) -> dict:
        row = asdict(self)
        row["per_seed"] = list(self.per_seed)
        return row

    def overlaps(self, other: Interval) -> bool:
        """Whether the two intervals share a point (then the two cannot be told apart)."""
        return not (self.low > other.high or other.low > self.high)

    def text(self, spec: str = ".0%") -> str:
        """``"80% (95% CI 70% to 90%; t over 3 seeds)"``; without bounds, the estimate and why."""
        if not self.defined:
            return f"{self.estimate:{spec}} ({self.method})"
        bounds = f"{self.low:{spec}} to {self.high:{spec}}"
        return f"{self.estimate:{spec}} ({self.level:.0%} CI {bounds}; {self.method})"


def _check_level(level: float) -> None:
    if isinstance(level, bool) or not isinstance(level, int | float) or not 0.0 < level < 1.0:
        raise ValueError(f"level must be a number in (0, 1), got {level!r}")


def _check_count(name: str, n) -> int:
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ValueError(f"{name} must be an integer >= 1, got {n!r}")
    return int(n)


def _finite_array(name: str, values, ndim: int) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != ndim or array.size == 0:
        raise ValueError(f"{name} must be a non-empty {ndim}-D array, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name} must be finite (a NaN is a value a run never wrote), got {array!r}")
    return array


def _clip(low: float, high: float, bounds: tuple[float, float]) -> tuple[float, float]:
    return float(np.clip(low, *bounds)), float(np.clip(high, *bounds))


def wilson_interval(rate: float, n: int, *, z: float = 1.96) -> tuple[float, float]:
    """The Wilson score interval (95% for ``z = 1.96``) of a rate observed over ``n`` independent trials,
    inside [0, 1]: at a rate of 0 the lower bound is exactly 0, at 1 the upper bound exactly 1."""
    n = _check_count("n", n)
    if isinstance(rate, bool) or not isinstance(rate, int | float | np.floating) or not 0.0 <= rate <= 1.0:
        raise ValueError(f"rate must be a number in [0, 1], got {rate!r}")
    if isinstance(z, bool) or not isinstance(z, int | float) or not (0.0 < z < math.inf):
        raise ValueError(f"z must be a finite number > 0, got {z!r}")
    centre = (rate + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(rate * (1 - rate) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    low = 0.0 if rate == 0.0 else centre - half
    high = 1.0 if rate == 1.0 else centre + half
    return _clip(low, high, (0.0, 1.0))


def episode_interval(outcomes, *, level: float = LEVEL) -> Interval:
    """The Wilson interval of the rate of ``outcomes`` (one 0/1 or bool per episode) of one policy,
    where the episodes are the only randomness (a fixed controller, one trained policy as itself)."""
    _check_level(level)
    array = _finite_array("outcomes", outcomes, 1)
    if not np.all((array == 0) | (array == 1)):
        raise ValueError("outcomes must be 0/1 (or bool), one per episode")
    rate = float(array.mean())
    low, high = wilson_interval(rate, array.size, z=float(stats.norm.ppf(0.5 + level / 2)))
    return Interval(rate, low, high, f"Wilson over {array.size} episodes", 1, array.size, level=level)


def share_interval(flags, *, level: float = LEVEL) -> Interval:
    """The share of training seeds for which ``flags`` (one 0/1 or bool per seed) holds, with Wilson's
    interval: each seed is one independent trial of the recipe."""
    one = episode_interval(flags, level=level)
    return Interval(
        one.estimate,
        one.low,
        one.high,
        f"Wilson over {one.n_episodes} seeds",
        int(one.n_episodes),
        None,
        tuple(float(f) for f in np.asarray(flags, dtype=float)),
        level,
    )


def _t_bounds(estimate: float, variance: float, df: float, level: float) -> tuple[float, float]:
    if variance <= 0.0:
        return estimate, estimate
    half = float(stats.t.ppf(0.5 + level / 2, df)) * math.sqrt(variance)
    return estimate - half, estimate + half


def seed_interval(
    values, *, level: float = LEVEL, bounds: tuple[float, float] = (-math.inf, math.inf), n_episodes=None
) -> Interval:
    """The mean of one value per training seed and its Student t interval (``bounds``: the quantity's
    range, e.g. (0, 1) for a rate). With one seed there is no interval over seeds: NaN bounds."""
    _check_level(level)
    array = _finite_array("values (one per seed)", values, 1)
    estimate, n = float(array.mean()), array.size
    if n == 1:
        return Interval(
            estimate,
            math.nan,
            math.nan,
            "one seed: no interval over seeds",
            1,
            n_episodes,
            (estimate,),
            level,
        )
    low, high = _t_bounds(estimate, float(array.var(ddof=1)) / n, n - 1, level)
    return Interval(
        estimate,
        *_clip(low, high, bounds),
        f"t over {n} seeds",
        n,
        n_episodes,
        tuple(map(float, array)),
        level,
    )


def welch_interval(a, b, *, level: float = LEVEL, bounds=(-math.inf, math.inf)) -> Interval:
    """mean(a) - mean(b) for independent sets of seeds (one value per seed each): Welch's standard error
    with the smaller side's degrees of freedom (Hsu's conservative choice: Welch-Satterthwaite's covers
    about 92% at 3 seeds against 5); NaN bounds where either side has a single seed."""
    _check_level(level)
    a, b = _finite_array("a (one per seed)", a, 1), _finite_array("b (one per seed)", b, 1)
    estimate = float(a.mean() - b.mean())
    seeds = (a.size, b.size)
    if min(seeds) < 2:
        return Interval(
            estimate,
            math.nan,
            math.nan,
            "one seed on a side: no interval over seeds",
            min(seeds),
            level=level,
        )
    va, vb = a.var(ddof=1) / a.size, b.var(ddof=1) / b.size
    variance = float(va + vb)
    low, high = _t_bounds(estimate, variance, min(seeds) - 1, level)
    return Interval(
        estimate,
        *_clip(low, high, bounds),
        f"Welch-Hsu t over {a.size} and {b.size} seeds",
        min(seeds),
        level=level,
    )


def _crossed(tables: list[np.ndarray], weights: list[float]) -> tuple[float, float, float]:
    """(estimate, variance, Satterthwaite df) of sum_g w_g mean(Y_g) for seed x layout tables Y_g that
    share their layouts (columns), under Y_sl = mu + a_s + b_l + e_sl with every term random.

    Var = sum_g w_g^2 (MS_seed - MS_resid) / (S_g L)  [the seeds' share, 0 where it estimates negative,
    and absent for a one-seed table, whose rows are not replications]  +  var_l(d_l) / L, with d_l the
    weighted layout means (the layouts' share and the residual, paired by layout)."""
    n_layouts = tables[0].shape[1]
    terms: list[tuple[float, float, float]] = []  # (coefficient, mean square, its degrees of freedom)
    seed_dfs: list[int] = []  # the df of each table whose seeds' variance counts
    for table, w in zip(tables, weights):
        n_seeds = table.shape[0]
        if n_seeds < 2 or n_layouts < 2:
            continue
        rows, cols = table.mean(axis=1), table.mean(axis=0)
        ms_seed = n_layouts * float(rows.var(ddof=1))
        resid = table - rows[:, None] - cols[None, :] + table.mean()
        df_resid = (n_seeds - 1) * (n_layouts - 1)
        ms_resid = float(np.sum(resid**2)) / df_resid
        if ms_seed > ms_resid:
            c = w * w / (n_seeds * n_layouts)
            terms += [(c, ms_seed, n_seeds - 1), (-c, ms_resid, df_resid)]
            seed_dfs.append(n_seeds - 1)
    d = sum(w * table.mean(axis=0) for table, w in zip(tables, weights))
    if n_layouts > 1:
        terms.append((1.0 / n_layouts, float(np.var(d, ddof=1)), n_layouts - 1))
    variance = sum(c * ms for c, ms, _ in terms)
    denominator = sum((c * ms) ** 2 / df for c, ms, df in terms)
    df = variance**2 / denominator if denominator > 0 else 1.0
    # Satterthwaite's df is liberal at few seeds (about 92% coverage at 3): where the seeds' variance
    # counts, the df are at most those of the fewest seeds that carry it (95-97% at 3, 5 and 10 seeds).
    return float(d.mean()), max(variance, 0.0), min([df, *seed_dfs])


def crossed_interval(outcomes, *, level: float = LEVEL, bounds: tuple[float, float] = (0.0, 1.0)) -> Interval:
    """The mean of a seed x layout table (every seed evaluated on the same layouts) and its two-way
    random-effects t interval (Satterthwaite's degrees of freedom): the interval of the recipe's rate
    over new seeds and new layouts. For 0/1 outcomes it is never narrower than the Wilson interval of
    the pooled episodes (which it would undercut only where every outcome is the same)."""
    _check_level(level)
    table = _finite_array("outcomes (seeds x layouts)", outcomes, 2)
    n_seeds, n_layouts = table.shape
    per_seed = tuple(map(float, table.mean(axis=1)))
    if n_seeds == 1:
        if np.all((table == 0) | (table == 1)):
            one = episode_interval(table[0], level=level)
            return Interval(
                one.estimate,
                one.low,
                one.high,
                f"{one.method} of one seed (its variance not included)",
                1,
                n_layouts,
                per_seed,
                level,
            )
        return seed_interval(per_seed, level=level, bounds=bounds, n_episodes=n_layouts)
    estimate, variance, df = _crossed([table], [1.0])
    low, high = _t_bounds(estimate, variance, df, level)
    if np.all((table == 0) | (table == 1)):
        w_low, w_high = wilson_interval(estimate, table.size, z=float(stats.norm.ppf(0.5 + level / 2)))
        low, high = min(low, w_low), max(high, w_high)
    return Interval(
        estimate,
        *_clip(low, high, bounds),
        f"two-way t over {n_seeds} seeds x {n_layouts} layouts",
        n_seeds,
        n_layouts,
        per_seed,
        level,
    )


def difference_interval(a, b, *, level: float = LEVEL, bounds: tuple[float, float] = (-1.0, 1.0)) -> Interval:
    """mean(A) - mean(B) for two seed x layout tables on the same layouts (column ``l`` of both is one
    layout), paired by layout, with its two-way t interval. A fixed controller is a table of one row.
    ``per_seed`` holds A's per-seed values minus B's mean."""
    _check_level(level)
    a = _finite_array("a (seeds x layouts)", a, 2)
    b = _finite_array("b (seeds x layouts)", b, 2)
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"a and b must share their layouts (columns), got {a.shape[1]} and {b.shape[1]}")
    estimate, variance, df = _crossed([a, b], [1.0, -1.0])
    low, high = _t_bounds(estimate, variance, df, level)
    per_seed = tuple(float(v) for v in a.mean(axis=1) - b.mean())
    return Interval(
        estimate,
        *_clip(low, high, bounds),
        f"two-way t, paired by layout, over {a.shape[0]} and {b.shape[0]} seeds x {a.shape[1]} layouts",
        a.shape[0],
        a.shape[1],
        per_seed,
        level,
    )


def seeds_needed(
    effect: float, sd: float, *, level: float = LEVEL, power: float = 0.8, groups: int = 1, most: int = 10_000
) -> int | None:
    """The fewest seeds (per group) for which a two-sided t-test at ``1 - level`` detects a true
    ``effect`` with probability ``power``, the seeds varying with standard deviation ``sd`` (Colas et
    al. 2018): one group against a fixed value, or two independent groups (``groups=2``). ``None`` where
    more than ``most`` would be needed (or the effect is 0)."""
    _check_level(level)
    if not 0.0 < power < 1.0:
        raise ValueError(f"power must lie in (0, 1), got {power!r}")
    if groups not in (1, 2):
        raise ValueError(f"groups must be 1 or 2, got {groups!r}")
    if not (math.isfinite(effect) and math.isfinite(sd) and sd >= 0.0):
        raise ValueError(f"effect must be finite and sd finite and >= 0, got {effect!r}, {sd!r}")
    if effect == 0.0:
        return None
    if sd == 0.0:
        return 2
    alpha, d = 1.0 - level, abs(effect) / sd
    for n in range(2, most + 1):
        df = groups * (n - 1)
        noncentrality = d * math.sqrt(n / groups)
        critical = stats.t.ppf(1 - alpha / 2, df)
        if stats.nct.sf(critical, df, noncentrality) + stats.nct.cdf(-critical, df, noncentrality) >= power:
            return n
    return None


def mean_ci(samples, *, level: float = LEVEL) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over axis 0 (the seeds) and its pointwise Student t interval: the bands of the book's
    curves. ``samples`` has shape ``(n_seeds, ...)``; returns ``(mean, low, high)``, each of shape
    ``(...)``. With one seed there is no interval (NaN bounds: no band); where a seed has no value
    (NaN) the mean and its interval are NaN; where every seed gave the same value, that value."""
    _check_level(level)
    samples = np.asarray(samples, dtype=float)
    if samples.ndim == 0 or samples.shape[0] == 0:
        raise ValueError("samples must have at least one seed along axis 0")
    n = samples.shape[0]
    mean = samples.mean(axis=0)
    if n == 1:
        nan = np.full_like(mean, np.nan)
        return mean, nan, nan.copy()
    half = stats.t.ppf(0.5 + level / 2, n - 1) * samples.std(axis=0, ddof=1) / math.sqrt(n)
    return mean, mean - half, mean + half


def power_text(interval: Interval, *, size: float = 0.0, spec: str = ".0%") -> str:
    """What a verdict on ``interval`` against ``size`` would need: the interval, its seeds, and the
    seeds a two-sided t-test (5%, power 80%) needs to tell the measured effect apart from ``size``
    given the seeds' measured spread (Colas et al. 2018)."""
    head = interval.text(spec)
    if interval.n_seeds < 2:
        return f"{head}; one seed: no spread between seeds to size a power analysis on"
    sd = float(np.std(interval.per_seed, ddof=1)) if len(interval.per_seed) > 1 else float("nan")
    if not np.isfinite(sd):
        return head
    needed = seeds_needed(interval.estimate - size, sd)
    if needed is None:
        return f"{head}; more than 10,000 seeds would be needed to tell this effect from {size:{spec}}"
    return f"{head}; about {needed} seeds would tell an effect of this size (t-test, 80% power at 5%)"
