"""The book's statistics: bootstrap intervals over seeds, Wilson intervals over episodes."""

import warnings

import numpy as np
import pytest
from scipy import stats

from thesis_lib.core.stats import mean_ci, rate_interval, wilson_interval


def test_wilson_interval_matches_scipys_binomial_test():
    for successes, n in ((50, 100), (0, 20), (19, 20), (7, 200)):
        expected = stats.binomtest(successes, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson_interval(successes / n, n) == pytest.approx((expected.low, expected.high), abs=2e-4)
    with pytest.raises(ValueError, match="n must be at least 1"):
        wilson_interval(0.5, 0)


def test_mean_ci_brackets_the_mean_and_collapses_for_one_seed():
    samples = np.random.default_rng(0).normal(10.0, 1.0, size=(30, 2))
    mean, low, high = mean_ci(samples)
    assert np.all(low < mean) and np.all(mean < high)
    assert np.all(high - low < 1.2)  # about 4 standard errors of 1/sqrt(30)
    one = mean_ci(samples[:1])
    np.testing.assert_array_equal(one[1], one[0])
    with pytest.raises(ValueError, match="level"):
        mean_ci(samples, level=1.5)


def test_rate_interval_is_wilson_for_one_seed_and_a_bootstrap_over_several():
    assert rate_interval(np.array([0.03]), 100) == pytest.approx((0.03, *wilson_interval(0.03, 100)))
    mean, low, high = rate_interval(np.array([0.2, 0.3, 0.25]), 100)
    assert mean == pytest.approx(0.25) and 0.2 <= low < mean < high <= 0.3


def test_mean_ci_keeps_constant_and_missing_columns_without_a_warning():
    samples = np.array([[1.0, 2.0, np.nan, 0.0], [1.0, 3.0, 5.0, 1.0], [1.0, 4.0, 6.0, 0.5]])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # scipy's DegenerateDataWarning would fail the test
        mean, low, high = mean_ci(samples)
    assert (mean[0], low[0], high[0]) == (1.0, 1.0, 1.0)  # every seed the same: the value itself
    assert np.isnan([mean[2], low[2], high[2]]).all()  # a seed without a value: no mean, no interval
    assert low[1] < mean[1] < high[1] and low[3] < mean[3] < high[3]
