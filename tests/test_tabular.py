"""Tabular algorithms against exact answers (thesis 002, Algorithms 1-4, eq. 2.17, Theorem 1)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from thesis_lib.rl import tabular
from thesis_lib.rl.gridworld import grid_world

seeds = st.integers(min_value=0, max_value=2**32 - 1)


def two_state_chain(gamma=0.9):
    """s0 --a0--> s0 (reward 1), s0 --a1--> s1 (reward 0); s1 --any--> s1 (reward 2)."""
    P = np.zeros((2, 2, 2))
    P[0, 0, 0] = P[0, 1, 1] = P[1, :, 1] = 1.0
    R = np.array([[1.0, 0.0], [2.0, 2.0]])
    return tabular.FiniteMDP(P=P, R=R, gamma=gamma)


def test_policy_evaluation_matches_the_hand_solution():
    mdp = two_state_chain(0.9)
    # always a1: V(s1) = 2 / (1 - 0.9) = 20, V(s0) = 0 + 0.9 * 20 = 18
    assert np.allclose(tabular.policy_evaluation(mdp, np.array([1, 0])), [18.0, 20.0])
    # always a0: V(s0) = 1 / 0.1 = 10
    assert np.allclose(tabular.policy_evaluation(mdp, np.array([0, 0])), [10.0, 20.0])


def test_value_iteration_finds_the_hand_optimum():
    result = tabular.value_iteration(two_state_chain(0.9), tol=1e-12)
    assert result.converged
    assert np.allclose(result.values, [18.0, 20.0], atol=1e-12)
    assert result.policy[0] == 1


@settings(max_examples=25, deadline=None)
@given(
    seed=seeds,
    n_states=st.integers(2, 15),
    n_actions=st.integers(1, 4),
    gamma=st.sampled_from([0.0, 0.5, 0.9, 0.99]),
)
def test_value_and_policy_iteration_agree_on_random_mdps(seed, n_states, n_actions, gamma):
    mdp = tabular.random_mdp(n_states, n_actions, gamma=gamma, seed=seed, branching=min(3, n_states))
    vi = tabular.value_iteration(mdp, tol=1e-10)
    pi = tabular.policy_iteration(mdp)
    assert vi.converged and pi.converged
    assert np.max(np.abs(vi.values - pi.values)) <= 1e-8
    # PI's values are the exact values of its policy, and satisfy the optimality equation.
    assert np.allclose(pi.values, tabular.policy_evaluation(mdp, pi.policy), atol=1e-10)
    assert np.allclose(tabular.bellman_optimality(mdp, pi.values), pi.values, atol=1e-9)
    # the VI policy is optimal too (Theorem 1), whatever ties it broke differently
    assert np.allclose(tabular.policy_evaluation(mdp, vi.policy), pi.values, atol=1e-7)


@settings(max_examples=25, deadline=None)
@given(seed=seeds)
def test_closed_form_evaluation_is_the_fixed_point_of_the_expectation_operator(seed):
    mdp = tabular.random_mdp(8, 3, gamma=0.8, seed=seed)
    policy = np.random.default_rng(seed).dirichlet(np.ones(3), size=8)
    V = tabular.policy_evaluation(mdp, policy)
    assert np.allclose(tabular.bellman_expectation(mdp, policy, V), V, atol=1e-10)


@settings(max_examples=25, deadline=None)
@given(seed=seeds)
def test_optimality_operator_is_a_gamma_contraction(seed):
    mdp = tabular.random_mdp(10, 3, gamma=0.7, seed=seed)
    U, W = np.random.default_rng(seed).standard_normal((2, 10))
    lhs = np.max(np.abs(tabular.bellman_optimality(mdp, U) - tabular.bellman_optimality(mdp, W)))
    assert lhs <= 0.7 * np.max(np.abs(U - W)) + 1e-12


def small_world():
    return grid_world(("...", ".#.", "..G"), slip=0.0, gamma=0.9)


def test_q_learning_reaches_q_star_under_glie():
    """Tolerance 0.05 on max |Q - Q*| (Q* entries lie in [-5.7, 0]) after 4000 episodes."""
    mdp = small_world().mdp
    q_star = tabular.action_values(mdp, tabular.policy_iteration(mdp).values)
    for seed in range(3):
        result = tabular.q_learning(
            mdp, episodes=4000, seed=seed, epsilon=tabular.glie_epsilon(100), alpha_power=0.6
        )
        assert np.max(np.abs(result.Q - q_star)) < 0.05


def test_sarsa_reaches_v_star_and_an_optimal_policy_under_glie():
    """SARSA updates the pairs its greedy policy avoids only when it explores, so its values
    converge along optimal actions first: tolerance 0.05 on max_s |max_a Q(s, a) - V*(s)|."""
    mdp = small_world().mdp
    exact = tabular.policy_iteration(mdp)
    for seed in range(3):
        result = tabular.sarsa(
            mdp, episodes=4000, seed=seed, epsilon=tabular.glie_epsilon(10), alpha_power=0.6
        )
        assert np.max(np.abs(result.Q.max(axis=1) - exact.values)) < 0.05
        greedy = tabular.greedy_policy(result.Q)
        assert np.allclose(tabular.policy_evaluation(mdp, greedy), exact.values, atol=1e-9)


def test_sarsa_target_with_a_greedy_action_is_the_q_learning_target():
    rng = np.random.default_rng(0)
    for _ in range(200):
        Q = rng.standard_normal((4, 3))
        s_next, r = int(rng.integers(4)), float(rng.standard_normal())
        greedy = int(np.argmax(Q[s_next]))
        assert tabular.sarsa_target(Q, r, s_next, greedy, 0.9, False) == tabular.q_learning_target(
            Q, r, s_next, 0.9, False
        )
    Q = np.array([[0.0, 1.0]])
    assert tabular.sarsa_target(Q, 0.0, 0, 0, 0.9, False) != tabular.q_learning_target(Q, 0.0, 0, 0.9, False)
    assert tabular.q_learning_target(Q, 2.0, 0, 0.9, True) == 2.0  # a terminal s' has no future


def test_q_learning_reaches_q_star_in_a_slippery_world():
    """With slip 0.1 the targets are noisy: tolerance 0.3 on max |Q - Q*| after 6000 episodes."""
    mdp = grid_world(("...", ".#.", "..G"), slip=0.1, gamma=0.9).mdp
    q_star = tabular.action_values(mdp, tabular.policy_iteration(mdp).values)
    result = tabular.q_learning(
        mdp, episodes=6000, seed=0, epsilon=tabular.glie_epsilon(100), alpha_power=0.6
    )
    assert np.max(np.abs(result.Q - q_star)) < 0.3


def test_next_states_are_sampled_from_p():
    mdp = tabular.random_mdp(5, 2, gamma=0.5, seed=3, branching=3)
    rng = np.random.default_rng(0)
    draws = np.array([mdp.sample_next_state(2, 1, rng) for _ in range(20_000)])
    frequencies = np.bincount(draws, minlength=5) / len(draws)
    assert np.max(np.abs(frequencies - mdp.P[2, 1])) < 0.015  # about 4 binomial standard errors


def test_same_seed_same_q_table():
    mdp = small_world().mdp
    a = tabular.q_learning(mdp, episodes=100, seed=5)
    b = tabular.q_learning(mdp, episodes=100, seed=5)
    assert np.array_equal(a.snapshots, b.snapshots)


def test_snapshots_are_taken_every_eval_every_episodes():
    result = tabular.sarsa(small_world().mdp, episodes=120, seed=0, eval_every=50)
    assert result.snapshot_episodes.tolist() == [0, 50, 100, 120]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"P": np.ones((2, 1, 2)), "R": np.zeros((2, 1)), "gamma": 0.9}, "probability"),
        ({"P": np.ones((2, 1, 1)), "R": np.zeros((2, 1)), "gamma": 0.9}, "shape"),
        ({"P": np.full((2, 1, 2), 0.5), "R": np.zeros((2, 1)), "gamma": 1.0}, "gamma"),
        ({"P": np.full((2, 1, 2), 0.5), "R": np.zeros((3, 1)), "gamma": 0.5}, "R must"),
        (
            {
                "P": np.full((2, 1, 2), 0.5),
                "R": np.zeros((2, 1)),
                "gamma": 0.5,
                "terminal": np.array([True, False]),
            },
            "absorbing",
        ),
    ],
)
def test_bad_mdps_are_rejected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        tabular.FiniteMDP(**kwargs)


def test_bad_policies_and_parameters_are_rejected():
    mdp = two_state_chain()
    with pytest.raises(ValueError, match="actions in"):
        tabular.policy_evaluation(mdp, np.array([0, 5]))
    with pytest.raises(ValueError, match="shape"):
        tabular.policy_evaluation(mdp, np.zeros(3, dtype=int))
    with pytest.raises(ValueError, match="Robbins-Monro"):
        tabular.q_learning(mdp, episodes=1, seed=0, alpha_power=0.3)
    with pytest.raises(ValueError, match="scale"):
        tabular.glie_epsilon(0)


def test_grid_world_moves_and_walls():
    world = small_world()
    mdp = world.mdp
    start = 0  # cell (0, 0)
    right, down = 1, 2
    assert tuple(world.cells[np.argmax(mdp.P[start, right])]) == (0, 1)
    assert np.argmax(mdp.P[start, 0]) == start  # up: off the grid, stay
    centre_left = int(np.flatnonzero((world.cells == (1, 0)).all(axis=1))[0])
    assert np.argmax(mdp.P[centre_left, right]) == centre_left  # into the wall, stay
    assert tuple(world.cells[np.argmax(mdp.P[start, down])]) == (1, 0)
    assert mdp.terminal.sum() == 1 and np.allclose(mdp.R[~mdp.terminal], -1)


def test_grid_world_rejects_bad_layouts():
    with pytest.raises(ValueError, match="goal"):
        grid_world(("...",))
    with pytest.raises(ValueError, match="characters"):
        grid_world(("..X", "..G"))
    with pytest.raises(ValueError, match="slip"):
        grid_world(("..G",), slip=2.0)
