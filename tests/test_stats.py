"""The book's statistics: intervals over seeds and layouts, their coverage measured by simulation."""

import math

import numpy as np
import pytest
from scipy import stats
from scipy.special import expit

from thesis_lib.core.stats import (
    crossed_interval,
    difference_interval,
    episode_interval,
    mean_ci,
    seed_interval,
    seeds_needed,
    welch_interval,
    wilson_interval,
)

EXPERIMENTS = 2000  # simulated experiments per coverage check: a 95% interval covers 94-96% +- 1%


def test_wilson_interval_matches_scipys_binomial_test_and_stays_inside_zero_one():
    for successes, n in ((50, 100), (0, 20), (19, 20), (7, 200), (5, 5)):
        expected = stats.binomtest(successes, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson_interval(successes / n, n) == pytest.approx((expected.low, expected.high), abs=2e-4)
    for n in range(1, 2001):
        assert wilson_interval(0.0, n)[0] == 0.0 and wilson_interval(1.0, n)[1] == 1.0
    for bad in (1.5, -0.2, math.nan, "0.5", True):
        with pytest.raises(ValueError, match="rate must be"):
            wilson_interval(bad, 10)
    for bad in (0, -3, 2.5, True):
        with pytest.raises(ValueError, match="n must be"):
            wilson_interval(0.5, bad)
    with pytest.raises(ValueError, match="z must be"):
        wilson_interval(0.5, 10, z=-1.96)


def test_seed_interval_is_students_t_and_says_so():
    values = [0.325, 0.185, 0.63]
    interval = seed_interval(values)
    expected = stats.t.interval(0.95, 2, loc=np.mean(values), scale=stats.sem(values))
    assert (interval.low, interval.high) == pytest.approx(expected)
    assert interval.method == "t over 3 seeds" and interval.per_seed == tuple(values)
    clipped = seed_interval(values, bounds=(0.0, 1.0))
    assert clipped.low == 0.0 and clipped.high == pytest.approx(expected[1])
    one = seed_interval([0.4])
    assert not one.defined and "one seed" in one.method
    with pytest.raises(ValueError, match="finite"):
        seed_interval([0.1, math.nan])
    with pytest.raises(ValueError, match="level"):
        seed_interval(values, level=1.5)


def test_mean_ci_is_a_pointwise_t_band_with_no_band_for_one_seed():
    samples = np.random.default_rng(0).normal(10.0, 1.0, size=(30, 2))
    mean, low, high = mean_ci(samples)
    for k in range(2):
        expected = stats.t.interval(0.95, 29, loc=samples[:, k].mean(), scale=stats.sem(samples[:, k]))
        assert (low[k], high[k]) == pytest.approx(expected)
    one = mean_ci(samples[:1])
    np.testing.assert_array_equal(one[0], samples[0])
    assert np.isnan(one[1]).all() and np.isnan(one[2]).all()
    constant = mean_ci(np.array([[1.0, np.nan], [1.0, 2.0]]))
    assert (constant[1][0], constant[2][0]) == (1.0, 1.0) and np.isnan(constant[1][1])


def simulated_tables(rng, n_seeds, n_layouts=200, seed_sd=0.8, layout_sd=1.5, mu=0.8):
    """EXPERIMENTS seed x layout tables of goal outcomes (logit-normal seed and layout effects) and the
    true rate over new seeds and layouts, with the layout effects for a paired second agent."""
    a = rng.normal(0, seed_sd, size=(EXPERIMENTS, n_seeds, 1))
    b = rng.normal(0, layout_sd, size=(EXPERIMENTS, 1, n_layouts))
    outcomes = rng.random((EXPERIMENTS, n_seeds, n_layouts)) < expit(mu + a + b)
    big = np.random.default_rng(1)
    truth = expit(mu + big.normal(0, seed_sd, 400_000) + big.normal(0, layout_sd, 400_000)).mean()
    return outcomes.astype(float), b, truth


def coverage(intervals, truth) -> float:
    return float(np.mean([i.low <= truth <= i.high for i in intervals]))


@pytest.mark.parametrize("n_seeds", [3, 5, 10])
def test_every_interval_over_seeds_covers_near_its_nominal_level(n_seeds):
    rng = np.random.default_rng(100 + n_seeds)
    # one value per seed: normal around 0.7 with sd 0.15 (the check of the old bootstrap)
    values = rng.normal(0.7, 0.15, size=(EXPERIMENTS, n_seeds))
    assert 0.935 <= coverage([seed_interval(v) for v in values], 0.7) <= 0.965
    other = rng.normal(0.6, 0.05, size=(EXPERIMENTS, n_seeds + 2))
    welch = [welch_interval(v, w) for v, w in zip(values, other)]
    assert 0.94 <= coverage(welch, 0.1) <= 0.985  # Hsu's df: conservative
    # seed x layout tables: goal outcomes of n_seeds seeds on the same 200 layouts
    tables, layout_effects, truth = simulated_tables(rng, n_seeds)
    assert (
        0.93 <= coverage([crossed_interval(t) for t in tables], truth) <= 0.98
    )  # conservative by at most 3 points
    # paired difference against a fixed controller on the same layouts (its outcome one draw each)
    controller = (rng.random((EXPERIMENTS, 1, 200)) < expit(1.2 + 0.8 * layout_effects)).astype(float)
    big = np.random.default_rng(2).normal(0, 1.5, 400_000)
    controller_truth = expit(1.2 + 0.8 * big).mean()
    differences = [difference_interval(t, c) for t, c in zip(tables, controller)]
    assert 0.93 <= coverage(differences, truth - controller_truth) <= 0.98  # conservative by at most 3 points


def test_the_coverage_check_has_teeth_pooled_episodes_undercover():
    """A Wilson interval over the pooled episodes of 3 seeds ignores the seeds' variance: the same
    check that passes every method above finds it far below 95%."""
    tables, _, truth = simulated_tables(np.random.default_rng(7), 3)
    pooled = [wilson_interval(float(t.mean()), t.size) for t in tables]
    assert np.mean([low <= truth <= high for low, high in pooled]) < 0.6


def test_crossed_interval_bounds_lie_in_zero_one_and_one_seed_is_wilson():
    rng = np.random.default_rng(3)
    all_goal = np.ones((3, 50))
    interval = crossed_interval(all_goal)
    assert interval.estimate == 1.0 and interval.high == 1.0 and 0.97 < interval.low < 1.0
    one = crossed_interval(rng.integers(0, 2, size=(1, 40)))
    assert one.n_seeds == 1 and "Wilson" in one.method and "not included" in one.method
    table = rng.integers(0, 2, size=(4, 30)).astype(float)
    i = crossed_interval(table)
    assert 0.0 <= i.low <= i.estimate <= i.high <= 1.0 and len(i.per_seed) == 4
    with pytest.raises(ValueError, match="share their layouts"):
        difference_interval(table, table[:, :10])
    with pytest.raises(ValueError, match="2-D"):
        crossed_interval([0, 1, 1])


def test_difference_of_identical_tables_is_zero_and_episode_interval_is_wilson():
    table = np.random.default_rng(4).integers(0, 2, size=(3, 60)).astype(float)
    d = difference_interval(table, table)
    assert d.estimate == 0.0 and d.low <= 0.0 <= d.high
    e = episode_interval([1, 0, 1, 1])
    assert (e.low, e.high) == pytest.approx(wilson_interval(0.75, 4), abs=1e-4) and e.n_episodes == 4
    with pytest.raises(ValueError, match="0/1"):
        episode_interval([0.5, 1.0])


def test_seeds_needed_matches_a_textbook_power_calculation():
    # two groups, effect one sd: 17 per group for 80% power at alpha 0.05 (two-sided t-test)
    assert seeds_needed(1.0, 1.0, groups=2) == 17
    # one group against a fixed value, effect half an sd: 34
    assert seeds_needed(0.5, 1.0) == 34
    assert seeds_needed(0.0, 1.0) is None and seeds_needed(1e-6, 1.0) is None
    with pytest.raises(ValueError, match="power"):
        seeds_needed(1.0, 1.0, power=1.0)
