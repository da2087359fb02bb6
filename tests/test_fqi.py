"""Fitted value and Q iteration against exact answers (thesis 002, Algorithms 7-8, eq. 3.5, claims C6-C8)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from thesis_lib.highway.fqi import (
    KNNAverager,
    LeastSquaresLinear,
    QFunction,
    Transitions,
    fitted_q_iteration,
    fitted_value_iteration,
    tsitsiklis_van_roy_example,
)
from thesis_lib.highway.trees import FrozenTotallyRandomizedTrees, KDTreeRegressor, make_regressor
from thesis_lib.rl import tabular


class TableRegressor:
    """Exact tabular 'regression': the mean target of each distinct input row."""

    def fit(self, X, y):
        rows, inverse = np.unique(X, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        means = np.bincount(inverse, weights=y) / np.bincount(inverse)
        self.table = dict(zip(map(tuple, rows), means))
        return self

    def predict(self, X):
        return np.array([self.table[tuple(row)] for row in X])


class ConstantRegressor:
    """Predicts ``value`` everywhere, whatever it is fitted to."""

    def __init__(self, value):
        self.value = value

    def fit(self, X, y):
        return self

    def predict(self, X):
        return np.full(len(X), self.value)


def vi_q_iterates(mdp, n_iterations):
    """``Q_n = (K*)^{n-1} R``, n = 1..T, from value iteration's ``V_0 = 0, V_n = T* V_{n-1}``."""
    V, iterates = np.zeros(mdp.n_states), []
    for _ in range(n_iterations):
        iterates.append(tabular.action_values(mdp, V))
        V = tabular.bellman_optimality(mdp, V)
    return iterates


def q_table_history(batch, n_states, n_actions, gamma, n_iterations):
    """FQI with the exact tabular regressor; the callback records ``Q_n`` on every (s, a)."""
    every_state = np.arange(n_states, dtype=float)[:, None]
    return fitted_q_iteration(
        batch,
        lambda n: TableRegressor(),
        n_actions=n_actions,
        gamma=gamma,
        n_iterations=n_iterations,
        callback=lambda n, q: q.values(every_state),
    )


def deterministic_mdp_with_a_terminal_state(gamma=0.9):
    base = tabular.random_mdp(6, 3, gamma=gamma, seed=1, branching=1)
    P, R = base.P.copy(), base.R.copy()
    P[5], R[5] = 0.0, 0.0
    P[5, :, 5] = 1.0
    return tabular.FiniteMDP(P=P, R=R, gamma=gamma, terminal=np.arange(6) == 5)


def test_fqi_with_an_exact_regressor_is_value_iteration_on_a_deterministic_mdp():
    mdp = deterministic_mdp_with_a_terminal_state(0.9)
    s, a = np.repeat(np.arange(6), 3), np.tile(np.arange(3), 6)
    s_next = mdp.P[s, a].argmax(axis=1)
    batch = Transitions(s[:, None], a, mdp.R[s, a], s_next[:, None], mdp.terminal[s_next])
    result = q_table_history(batch, 6, 3, 0.9, 12)
    expected = vi_q_iterates(mdp, 12)
    previous = np.zeros((6, 3))
    for record, Q in zip(result.iterations, expected, strict=True):
        np.testing.assert_allclose(record.evaluation, Q, rtol=0, atol=1e-12)
        # every (s, a) is in the batch, so the recorded sup-norm is the sup-norm over the whole table
        assert record.sup_diff == pytest.approx(np.abs(Q - previous).max(), abs=1e-12)
        previous = Q
    np.testing.assert_array_equal(
        result.q_function.greedy(np.arange(6.0)[:, None]), expected[-1].argmax(axis=1)
    )


def test_fqi_with_an_exact_regressor_is_value_iteration_on_the_empirical_mdp():
    mdp = tabular.random_mdp(5, 2, gamma=0.8, seed=2)
    rng = np.random.default_rng(3)
    s, a = np.repeat(np.arange(5), 2 * 4), np.tile(np.repeat(np.arange(2), 4), 5)  # 4 samples of each pair
    s_next = np.array([mdp.sample_next_state(si, ai, rng) for si, ai in zip(s, a)])
    r = mdp.R[s, a] + 0.1 * rng.standard_normal(len(s))
    batch = Transitions(s[:, None], a, r, s_next[:, None], np.zeros(len(s), bool))
    counts = np.zeros((5, 2, 5))
    np.add.at(counts, (s, a, s_next), 1.0)
    reward_sums = np.zeros((5, 2))
    np.add.at(reward_sums, (s, a), r)
    empirical = tabular.FiniteMDP(P=counts / 4, R=reward_sums / 4, gamma=0.8)
    result = q_table_history(batch, 5, 2, 0.8, 10)
    for record, Q in zip(result.iterations, vi_q_iterates(empirical, 10), strict=True):
        np.testing.assert_allclose(record.evaluation, Q, rtol=0, atol=1e-10)


def continuous_batch(n=400, seed=0):
    """A drift on [-1, 1]^2 with actions {left, stay, right}; leaving the square past |x| = 0.95 is
    terminal."""
    rng = np.random.default_rng(seed)
    s, a = rng.uniform(-1, 1, (n, 2)), rng.integers(0, 3, n)
    s_next = np.clip(
        s + 0.2 * np.column_stack([a - 1, np.zeros(n)]) + 0.05 * rng.standard_normal((n, 2)), -1, 1
    )
    return Transitions(s, a, 1.0 - np.abs(s_next).sum(axis=1), s_next, np.abs(s_next[:, 0]) > 0.95)


def reused(model):
    """A factory that hands FQI the same instance at every iteration."""
    return lambda n: model


FIXED_KERNEL_FACTORIES = {  # each entry builds a fresh factory
    "kd-tree, a new one each iteration": lambda: lambda n: KDTreeRegressor(min_samples_split=5),
    "frozen trees, one instance": lambda: reused(
        FrozenTotallyRandomizedTrees(10, min_samples_split=5, random_state=0)
    ),
    "totally-randomized, same seed each iteration": lambda: (
        lambda n: make_regressor(
            "totally-randomized", n_estimators=10, min_samples_split=5, random_state=0, n_jobs=1
        )
    ),
}


@pytest.mark.parametrize("family", list(FIXED_KERNEL_FACTORIES))
def test_a_fixed_kernel_makes_fqi_contract_at_rate_gamma(family):
    result = fitted_q_iteration(
        continuous_batch(), FIXED_KERNEL_FACTORIES[family](), n_actions=3, gamma=0.9, n_iterations=20
    )
    diffs = np.array([record.sup_diff for record in result.iterations])
    assert np.all(diffs[1:] <= 0.9 * diffs[:-1] + 1e-12)  # claim C7
    assert diffs[-1] > 0  # the iterates still move: the check is not vacuous


def test_extra_trees_iterates_stay_within_the_eq_3_5_bounds():
    batch = continuous_batch()

    def factory(n):
        return make_regressor(
            "extra-trees", n_estimators=5, min_samples_split=2, random_state=100 + n, n_jobs=1
        )

    result = fitted_q_iteration(batch, factory, n_actions=3, gamma=0.9, n_iterations=15)
    for record in result.iterations:  # claim C6
        assert record.within_abs_bound and record.within_sharp_bounds
        assert record.abs_bound == pytest.approx(np.abs(batch.rewards).max() / 0.1)
        horizon = (1 - 0.9**record.n) / 0.1
        assert record.lower_bound == pytest.approx(min(batch.rewards.min() * horizon, batch.rewards.min()))
        assert record.upper_bound == pytest.approx(max(batch.rewards.max() * horizon, batch.rewards.max()))


def test_bound_flags_catch_a_regressor_that_exceeds_them():
    result = fitted_q_iteration(
        continuous_batch(50), lambda n: ConstantRegressor(1e6), n_actions=3, gamma=0.9, n_iterations=2
    )
    assert not any(r.within_abs_bound or r.within_sharp_bounds for r in result.iterations)
    assert [r.sup_diff for r in result.iterations] == [1e6, 0.0]


@pytest.mark.parametrize("name", ["extra-trees", "totally-randomized"])
def test_same_seeds_give_identical_iterates(name):
    batch = continuous_batch(200)

    def factory(n):
        return make_regressor(name, n_estimators=4, min_samples_split=3, random_state=10 + n, n_jobs=1)

    def run():
        return fitted_q_iteration(batch, factory, n_actions=3, gamma=0.9, n_iterations=5)

    first, second = run(), run()
    assert [dataclasses.replace(r, fit_seconds=0.0) for r in first.iterations] == [
        dataclasses.replace(r, fit_seconds=0.0) for r in second.iterations
    ]
    np.testing.assert_array_equal(
        first.q_function.values(batch.states), second.q_function.values(batch.states)
    )


def test_greedy_breaks_ties_toward_the_lowest_action():
    states = np.zeros((4, 2))
    assert QFunction(ConstantRegressor(3.0), 5).greedy(states).tolist() == [0, 0, 0, 0]
    assert QFunction(ConstantRegressor(3.0), 5).values(states).shape == (4, 5)


def test_transitions_validate_and_combine():
    batch = continuous_batch(10)
    both = Transitions.concatenate([batch.subset(4), batch])
    assert len(both) == 14
    np.testing.assert_array_equal(both.states[4:], batch.states)
    assert not both.states.flags.writeable
    good = dict(
        states=np.zeros((3, 2)),
        actions=np.zeros(3, int),
        rewards=np.zeros(3),
        next_states=np.zeros((3, 2)),
        terminal=np.zeros(3, bool),
    )
    for field, bad in [
        ("actions", np.zeros(3)),
        ("actions", -np.ones(3, int)),
        ("terminal", np.zeros(3)),
        ("rewards", np.zeros(4)),
        ("next_states", np.zeros((3, 3))),
        ("states", np.zeros(3)),
    ]:
        with pytest.raises(ValueError, match=field):
            Transitions(**{**good, field: bad})
    with pytest.raises(ValueError, match="n_actions"):
        fitted_q_iteration(
            batch, lambda n: TableRegressor(), n_actions=int(batch.actions.max()), gamma=0.9, n_iterations=1
        )


# --- fitted value iteration (Algorithm 7, Theorem 3) -----------------------------------------------


def test_fvi_with_an_averager_contracts_at_rate_gamma_to_its_fixed_point():
    mdp = tabular.random_mdp(12, 3, gamma=0.9, seed=3)
    averager = KNNAverager(np.random.default_rng(4).random((12, 2)), k=2)
    support = np.arange(0, 12, 2)
    result = fitted_value_iteration(mdp, support, averager, n_iterations=300)
    d = result.sup_diffs
    assert np.all(d[1:] <= 0.9 * d[:-1] + 1e-12)  # Theorem 3, claim C8
    fixed_point_gap = fitted_value_iteration(
        mdp, support, averager, n_iterations=1, V0=result.values
    ).sup_diffs[0]
    assert fixed_point_gap < 1e-10


def test_fvi_with_the_identity_averager_is_value_iteration():
    mdp = tabular.random_mdp(8, 2, gamma=0.7, seed=5)
    fvi = fitted_value_iteration(mdp, np.arange(8), KNNAverager(np.arange(8.0), k=1), n_iterations=20)
    vi = tabular.value_iteration(mdp, tol=1e-300, max_iter=20)
    np.testing.assert_allclose(fvi.values_history, vi.values_history, rtol=0, atol=1e-12)


@pytest.mark.parametrize("gamma", [0.9, 0.8])
def test_least_squares_fvi_diverges_on_the_tsitsiklis_van_roy_example_above_five_sixths(gamma):
    mdp, phi = tsitsiklis_van_roy_example(gamma)
    V0 = phi[:, 0]
    least_squares = fitted_value_iteration(mdp, [0, 1], LeastSquaresLinear(phi), n_iterations=40, V0=V0)
    growth = 6 * gamma / 5  # w_{t+1} = (6 gamma / 5) w_t
    np.testing.assert_allclose(
        least_squares.values_history, growth ** np.arange(41)[:, None] * V0, rtol=1e-10
    )
    assert np.all(np.diff(least_squares.sup_diffs) > 0) == (gamma > 5 / 6)  # claim C8
    averager = fitted_value_iteration(mdp, [0, 1], KNNAverager(phi, k=1), n_iterations=40, V0=V0)
    np.testing.assert_allclose(
        averager.values_history[1:], 2 * gamma ** np.arange(1, 41)[:, None] * np.ones(2)
    )
