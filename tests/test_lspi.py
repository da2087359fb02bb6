"""LSTD-Q and LSPI against exact answers (thesis 000, sec. 2.1.4, eqs. 2.11-2.12, Algorithm 5)."""

import numpy as np
import pytest

from thesis_lib.pvf import lspi as L
from thesis_lib.rl import tabular


def exact_q(mdp, policy):
    """``Q^pi = R + gamma P V^pi`` (eq. 2.11 at its fixed point)."""
    return tabular.action_values(mdp, tabular.policy_evaluation(mdp, policy))


def enumerated_samples(mdp, *, skip_terminal=True):
    """Every ``(s, a, s')`` with ``P(s' | s, a) > 0`` once, weighted by ``P``: the sample sums are then the
    model-based ones, with ``mu`` uniform over the enumerated pairs. Rewards are ``R(s, a)``."""
    s, a, s_next = np.nonzero(mdp.P > 0)
    keep = ~mdp.terminal[s] if skip_terminal else np.ones(len(s), bool)
    s, a, s_next = s[keep], a[keep], s_next[keep]
    return dict(
        s=s,
        a=a,
        r=mdp.R[s, a],
        s_next=s_next,
        terminal=mdp.terminal[s_next],
        sample_weight=mdp.P[s, a, s_next],
    )


def random_policy(mdp, seed):
    return np.random.default_rng(seed).integers(mdp.n_actions, size=mdp.n_states)


# --- LSTD-Q ------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_exact_lstdq_with_a_tabular_basis_is_q_pi(seed):
    mdp = tabular.random_mdp(12, 3, gamma=0.9, seed=seed)
    policy = random_policy(mdp, seed)
    w, info = L.lstdq_exact(mdp, np.eye(36), policy)
    assert info["solver"] == "solve"
    assert np.max(np.abs(w.reshape(12, 3) - exact_q(mdp, policy))) < 1e-8


def test_exact_lstdq_accepts_a_stochastic_policy():
    mdp = tabular.random_mdp(6, 2, gamma=0.8, seed=3)
    policy = np.random.default_rng(3).dirichlet(np.ones(2), size=6)
    w, _ = L.lstdq_exact(mdp, np.eye(12), policy)
    assert np.allclose(w.reshape(6, 2), exact_q(mdp, policy), atol=1e-10)


@pytest.mark.parametrize("seed", [0, 1])
def test_sample_lstdq_with_a_tabular_basis_is_q_pi_of_the_empirical_model(seed):
    S, A, n = 10, 3, 6000
    mdp = tabular.random_mdp(S, A, gamma=0.9, seed=seed)
    rng = np.random.default_rng(seed + 100)
    s, a = rng.integers(S, size=n), rng.integers(A, size=n)
    s_next = np.array([mdp.sample_next_state(si, ai, rng) for si, ai in zip(s, a)])
    r = mdp.R[s, a] + rng.standard_normal(n)  # noisy rewards: R_hat differs from R
    counts = np.zeros((S, A, S))
    np.add.at(counts, (s, a, s_next), 1.0)
    visits = counts.sum(axis=2)
    assert visits.min() >= 100  # every pair is covered many times
    R_hat = np.zeros((S, A))
    np.add.at(R_hat, (s, a), r)
    empirical = tabular.FiniteMDP(P=counts / visits[..., None], R=R_hat / visits, gamma=0.9)
    policy = random_policy(mdp, seed)
    w, info = L.lstdq(np.eye(S * A), A, s, a, r, s_next, np.zeros(n, bool), policy, 0.9, ridge=0.0)
    assert info["solver"] == "solve"
    q_hat = w.reshape(S, A)
    assert np.max(np.abs(q_hat - exact_q(empirical, policy))) < 1e-8
    assert np.max(np.abs(q_hat - exact_q(mdp, policy))) > 1e-3  # ... and not the true Q^pi


def test_sample_lstdq_equals_the_naive_per_sample_sums():
    """The count-based sums are the per-sample sums of sec. 2.1.4, terminal transitions included."""
    rng = np.random.default_rng(7)
    S, A, K, n = 15, 4, 6, 2000
    features = rng.standard_normal((S * A, K))
    s, a, s_next = rng.integers(S, size=n), rng.integers(A, size=n), rng.integers(S, size=n)
    r, terminal = rng.standard_normal(n), rng.random(n) < 0.2
    policy = rng.integers(A, size=S)
    phi = features[s * A + a]
    phi_next = features[s_next * A + policy[s_next]] * (1 - terminal)[:, None]
    A_naive = phi.T @ (phi - 0.9 * phi_next) + 1e-6 * np.eye(K)
    w_naive = np.linalg.solve(A_naive, phi.T @ r)
    w, info = L.lstdq(features, A, s, a, r, s_next, terminal, policy, 0.9)
    assert np.allclose(w, w_naive, rtol=1e-10, atol=1e-12)
    assert np.isclose(info["condition_number"], np.linalg.cond(A_naive), rtol=1e-8)


@pytest.mark.parametrize("seed", [0, 4])
def test_weighted_enumerated_samples_estimate_exactly_the_model_fixed_point(seed):
    """With every (s, a, s') weighted by P, the sample system is S*A times eq. 2.12 with uniform mu."""
    mdp = tabular.random_mdp(9, 2, gamma=0.9, seed=seed)
    features = np.random.default_rng(seed).standard_normal((18, 5))
    policy = random_policy(mdp, seed)
    w_exact, _ = L.lstdq_exact(mdp, features, policy)
    w_sample, _ = L.lstdq(features, 2, **enumerated_samples(mdp), policy=policy, gamma=0.9, ridge=0.0)
    assert np.allclose(w_sample, w_exact, rtol=1e-9, atol=1e-10)


def test_a_basis_spanning_q_pi_recovers_it_exactly():
    mdp = tabular.random_mdp(10, 3, gamma=0.9, seed=5)
    policy = random_policy(mdp, 5)
    q = exact_q(mdp, policy).reshape(-1)
    other = np.random.default_rng(5).standard_normal((30, 3))
    features = np.column_stack([other[:, :2], q, other[:, 2:]])  # Q^pi lies in span(Phi): T_pi keeps it there
    w, _ = L.lstdq_exact(mdp, features, policy)
    assert np.max(np.abs(features @ w - q)) < 1e-8
    assert np.allclose(w, [0, 0, 1, 0], atol=1e-8)
    w, _ = L.lstdq(features, 3, **enumerated_samples(mdp), policy=policy, gamma=0.9, ridge=0.0)
    assert np.max(np.abs(features @ w - q)) < 1e-8
    # a basis that does not span Q^pi gives a projection with a nonzero error
    w, _ = L.lstdq_exact(mdp, other, policy)
    assert np.max(np.abs(other @ w - q)) > 1e-2


def test_a_duplicated_feature_column_is_survived_and_flagged():
    mdp = tabular.random_mdp(8, 2, gamma=0.9, seed=6)
    policy = random_policy(mdp, 6)
    features = np.random.default_rng(6).standard_normal((16, 4))
    doubled = np.column_stack([features, features[:, 1]])
    samples = enumerated_samples(mdp)
    w, info = L.lstdq(features, 2, **samples, policy=policy, gamma=0.9, ridge=0.0)
    q_hat = features @ w
    assert info["condition_number"] < 1e4
    # ridge: a direct solve of a badly conditioned system, with nearly the same Q_hat
    w_ridge, info = L.lstdq(doubled, 2, **samples, policy=policy, gamma=0.9, ridge=1e-6)
    assert info["solver"] == "solve" and info["condition_number"] > 1e6
    assert np.isfinite(w_ridge).all() and np.max(np.abs(doubled @ w_ridge - q_hat)) < 1e-4
    # no ridge: singular, solved by least squares, with the same projected fixed point
    w_plain, info = L.lstdq(doubled, 2, **samples, policy=policy, gamma=0.9, ridge=0.0)
    assert info["solver"] == "lstsq" and info["condition_number"] > 1e12
    assert np.max(np.abs(doubled @ w_plain - q_hat)) < 1e-8
    assert np.isclose(w_plain[1], w_plain[4])  # the minimum-norm solution splits the weight evenly


def test_lstdq_rejects_malformed_input():
    features, s = np.eye(4), np.array([0, 1])
    ok = dict(
        a=np.array([0, 1]),
        r=np.zeros(2),
        s_next=np.array([1, 0]),
        terminal=np.zeros(2, bool),
        policy=np.array([0, 0]),
        gamma=0.9,
    )
    L.lstdq(features, 2, s, **ok)
    with pytest.raises(ValueError, match="multiple of n_actions"):
        L.lstdq(np.eye(5), 2, s, **ok)
    with pytest.raises(ValueError, match="s_next"):
        L.lstdq(features, 2, s, **{**ok, "s_next": np.array([0, 2])})
    with pytest.raises(ValueError, match="terminal must be boolean"):
        L.lstdq(features, 2, s, **{**ok, "terminal": np.zeros(2)})
    with pytest.raises(ValueError, match="gamma"):
        L.lstdq(features, 2, s, **{**ok, "gamma": 1.0})


# --- LSPI --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_tabular_lspi_on_the_exact_model_reaches_the_optimal_policy(seed):
    S, A = 15, 3
    mdp = tabular.random_mdp(S, A, gamma=0.9, seed=seed)
    optimum = tabular.value_iteration(mdp, tol=1e-10).values
    result = L.lspi(np.eye(S * A), A, **enumerated_samples(mdp), config=L.LSPIConfig(ridge=0.0), seed=seed)
    assert result.converged and result.converged_at == result.n_iterations <= 16
    assert result.cycle is None
    assert np.max(np.abs(tabular.policy_evaluation(mdp, result.final_policy) - optimum)) < 1e-6
    # uniform weights: the tabular fixed point is Q* itself (up to the S*A scaling of mu)
    q_star = tabular.action_values(mdp, optimum)
    assert np.max(np.abs(result.q_values(np.eye(S * A), A) - q_star)) < 1e-6
    assert np.max(np.abs(result.state_values(np.eye(S * A), A) - optimum)) < 1e-6
    assert L.bellman_residual(mdp, np.eye(S * A), result.final_weights) < 1e-12
    assert result.weights.shape == (result.n_iterations + 1, S * A)
    assert result.policies.shape == (result.n_iterations, S)
    assert result.step_norms[-1] < 1e-3 <= result.step_norms[0]


def chain_with_absorbing_goal(n=6, success=0.9, gamma=0.9):
    """States 0..n-1 on a line, goal n-1 absorbing; actions left/right succeed with ``success``, else stay;
    reward 1 on entering the goal (so R(s, a) = P(goal | s, a) off the goal)."""
    P = np.zeros((n, 2, n))
    for s in range(n - 1):
        for a, step in enumerate((-1, 1)):
            P[s, a, min(max(s + step, 0), n - 1)] += success
            P[s, a, s] += 1 - success
    P[n - 1, :, n - 1] = 1.0
    R = P[:, :, n - 1].copy()
    R[n - 1] = 0.0
    terminal = np.zeros(n, bool)
    terminal[n - 1] = True
    return tabular.FiniteMDP(P=P, R=R, gamma=gamma, terminal=terminal)


def test_terminal_transitions_are_not_bootstrapped():
    """The goal's own pairs are learned from pass-through samples (spec A11 collection), so its features
    carry nonzero values; only the terminal flags keep them out of the targets of the pairs entering it."""
    mdp = chain_with_absorbing_goal()
    S, A = mdp.n_states, mdp.n_actions
    q_star = tabular.action_values(mdp, tabular.value_iteration(mdp, tol=1e-12).values)
    samples = enumerated_samples(mdp)
    # pass-through transitions out of the goal, as if it were an ordinary cell, with reward 5 to make
    # Q_hat(goal, .) large
    goal = S - 1
    extra = dict(
        s=np.array([goal, goal]),
        a=np.array([0, 1]),
        r=np.array([5.0, 5.0]),
        s_next=np.array([goal - 1, goal]),
        terminal=np.array([False, False]),
        sample_weight=np.array([1.0, 1.0]),
    )
    batch = {key: np.concatenate([samples[key], extra[key]]) for key in samples}
    config = L.LSPIConfig(ridge=0.0, init="zeros")
    result = L.lspi(np.eye(S * A), A, **batch, config=config, seed=None)
    assert result.converged
    q_hat = result.q_values(np.eye(S * A), A)
    assert np.abs(q_hat[goal]).max() > 1.0
    assert np.max(np.abs(q_hat[:goal] - q_star[:goal])) < 1e-8
    # ignoring the flags bootstraps from Q_hat(goal, .) and is visibly wrong
    ignored = L.lspi(
        np.eye(S * A), A, **{**batch, "terminal": np.zeros(len(batch["s"]), bool)}, config=config, seed=None
    )
    assert np.max(np.abs(ignored.q_values(np.eye(S * A), A)[:goal] - q_star[:goal])) > 0.1


def test_terminal_goal_without_goal_samples_falls_back_and_gives_q_star():
    """Dropping the goal's own transitions (spec A11) leaves zero rows in A: least squares gives w =
    0 there."""
    mdp = chain_with_absorbing_goal(8)
    q_star = tabular.action_values(mdp, tabular.value_iteration(mdp, tol=1e-12).values)
    result = L.lspi(np.eye(16), 2, **enumerated_samples(mdp), config=L.LSPIConfig(ridge=0.0), seed=0)
    assert result.converged and set(result.solvers) == {"lstsq"}
    assert np.max(np.abs(result.q_values(np.eye(16), 2) - q_star)) < 1e-8
    assert np.all(result.final_policy[:-1] == 1)  # always right, towards the goal
    w_exact, _ = L.lstdq_exact(mdp, np.eye(16), result.final_policy)
    assert np.max(np.abs(w_exact.reshape(8, 2) - q_star)) < 1e-8


def one_feature_two_cycle():
    """Every transition goes to state 1; R = [[-1, 2], [1, -1]]; phi(s, 0) = 2, phi(s, 1) = 1 (K = 1).

    With ``w > 0`` the greedy action is 0 everywhere, with ``w < 0`` it is 1. One sample per pair gives
    ``b = 1`` and ``A = 10 - 0.9 * 6 * phi(1, pi(1))``: ``pi = 0`` gives ``A = -0.8``, ``w = -1.25``
    (so next ``pi = 1``); ``pi = 1`` gives ``A = 4.6``, ``w = 1 / 4.6`` (so next ``pi = 0``).
    """
    features = np.array([[2.0], [1.0], [2.0], [1.0]])
    samples = dict(
        s=np.array([0, 0, 1, 1]),
        a=np.array([0, 1, 0, 1]),
        r=np.array([-1.0, 2.0, 1.0, -1.0]),
        s_next=np.array([1, 1, 1, 1]),
        terminal=np.zeros(4, bool),
    )
    return features, samples


def test_a_two_cycle_is_detected():
    features, samples = one_feature_two_cycle()
    result = L.lspi(features, 2, **samples, config=L.LSPIConfig(init="zeros", ridge=0.0), seed=None)
    assert not result.converged and result.converged_at is None
    assert result.n_iterations == 16 and result.cycle == 2
    assert np.allclose(result.weights[1::2, 0], -1.25) and np.allclose(result.weights[2::2, 0], 1 / 4.6)
    assert np.array_equal(result.policies[-2:], [[1, 1], [0, 0]])


def test_detect_cycle_on_hand_made_sequences():
    A, B, C = [0, 0], [0, 1], [1, 1]
    assert L.detect_cycle([A, B, A, B]) == 2
    assert L.detect_cycle([C, C, A, B, A, B]) == 2
    assert L.detect_cycle([A, B, C, A, B, C]) == 3
    assert L.detect_cycle([B, A, B, C, A, B, C]) == 3
    assert L.detect_cycle([A, B, A]) is None  # only one and a half periods
    assert L.detect_cycle([A, B, C, C]) is None  # settled: period 1
    assert L.detect_cycle([A, B, A, C]) is None
    assert L.detect_cycle([A]) is None and L.detect_cycle([]) is None


def test_converged_runs_report_no_cycle_and_respect_max_iter():
    features, samples = one_feature_two_cycle()
    result = L.lspi(features, 2, **samples, config=L.LSPIConfig(init="zeros", max_iter=3), seed=None)
    assert result.n_iterations == 3 and not result.converged and result.cycle is None  # A B A: too short


def test_same_seed_same_weights_and_zeros_ignore_the_seed():
    rng = np.random.default_rng(11)
    S, A, K, n = 20, 4, 8, 3000
    features = rng.standard_normal((S * A, K))
    batch = dict(
        s=rng.integers(S, size=n),
        a=rng.integers(A, size=n),
        r=rng.random(n),
        s_next=rng.integers(S, size=n),
        terminal=rng.random(n) < 0.05,
    )
    first = L.lspi(features, A, **batch, seed=123)
    again = L.lspi(features, A, **batch, seed=123)
    other = L.lspi(features, A, **batch, seed=124)
    assert np.array_equal(first.weights, again.weights) and np.array_equal(first.policies, again.policies)
    assert not np.array_equal(first.weights[0], other.weights[0])
    zeros = L.LSPIConfig(init="zeros")
    z1, z2 = (L.lspi(features, A, **batch, config=zeros, seed=seed) for seed in (1, 2))
    assert np.array_equal(z1.weights, z2.weights) and not z1.weights[0].any()
    assert np.array_equal(L.lspi(features, A, **batch, config=zeros, seed=None).weights, z1.weights)
    with pytest.raises(ValueError, match="seed"):
        L.lspi(features, A, **batch, seed=None)


def test_ties_go_to_the_lowest_action_or_the_previous_one():
    q = np.array([[1.0, 1.0, 0.0], [0.0, 2.0, 2.0 - 1e-14], [3.0, 1.0, 3.0]])
    assert np.array_equal(L.greedy_actions(q), [0, 1, 0])
    assert np.array_equal(L.greedy_actions(q, previous=np.array([1, 2, 1])), [1, 2, 0])


def test_bellman_residual_is_zero_at_q_pi_and_matches_a_hand_sum():
    mdp = tabular.random_mdp(7, 2, gamma=0.9, seed=8)
    policy = random_policy(mdp, 8)
    q = exact_q(mdp, policy)
    assert L.bellman_residual(mdp, np.eye(14), q.reshape(-1), policy) < 1e-20
    w = np.random.default_rng(8).standard_normal(14)
    Q = w.reshape(7, 2)
    greedy = Q.argmax(axis=1)
    target = mdp.R + 0.9 * mdp.P @ Q[np.arange(7), greedy]
    assert np.isclose(L.bellman_residual(mdp, np.eye(14), w), np.sum((Q - target) ** 2))


def test_bellman_residual_skips_terminal_pairs_and_does_not_bootstrap_from_them():
    mdp = chain_with_absorbing_goal(4)
    q_star = tabular.action_values(mdp, tabular.value_iteration(mdp, tol=1e-12).values)
    w = q_star.reshape(-1).copy()
    assert L.bellman_residual(mdp, np.eye(8), w) < 1e-18
    w[-2:] = 7.0  # values on the terminal state's pairs change nothing
    assert L.bellman_residual(mdp, np.eye(8), w) < 1e-18


# --- config and metrics ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("gamma", 1.0),
        ("gamma", -0.1),
        ("tol", 0.0),
        ("max_iter", 0),
        ("max_iter", 2.5),
        ("max_iter", True),
        ("ridge", -1e-6),
        ("init", "uniform"),
        ("tie_break", "random"),
    ],
)
def test_config_rejects_bad_values_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        L.LSPIConfig(**{field: value})


def test_config_error_lists_the_allowed_values():
    with pytest.raises(ValueError, match="normal.*zeros"):
        L.LSPIConfig(init="random")
    assert L.LSPIConfig() == L.LSPIConfig(
        gamma=0.9, tol=1e-3, max_iter=16, ridge=1e-6, init="normal", tie_break="lowest"
    )


def test_pad_curve():
    assert np.array_equal(L.pad_curve([0.1, 0.3], 5), [0.1, 0.3, 0.3, 0.3, 0.3])
    assert np.array_equal(L.pad_curve([0.2, 0.4], 2), [0.2, 0.4])
    with pytest.raises(ValueError):
        L.pad_curve([0.1, 0.2, 0.3], 2)
    with pytest.raises(ValueError):
        L.pad_curve([], 4)


def test_transfer_metrics_on_hand_made_curves():
    transfer = L.pad_curve([0.05, 0.08, 0.095, 0.1], 6)
    baseline = L.pad_curve([0.01, 0.02, 0.04, 0.06, 0.08], 6)
    metrics = L.transfer_metrics(transfer, baseline, 0.1, delta=0.05)
    assert np.isclose(metrics["jumpstart"], 0.04)
    assert np.isclose(metrics["asymptotic_gain"], 0.02)
    assert metrics["learning_speed"] == 3  # 0.095 >= 0.95 * 0.1
    assert metrics["baseline_learning_speed"] is None
    assert np.isclose(metrics["area_ratio"], (0.05 + 0.08 + 0.095 + 0.3) / (0.01 + 0.02 + 0.04 + 0.06 + 0.16))
    assert np.isnan(L.transfer_metrics([0.0], [0.0], 1.0)["area_ratio"])
    assert L.transfer_metrics([1.0], [0.0], 1.0)["area_ratio"] == np.inf
    with pytest.raises(ValueError):
        L.transfer_metrics([0.1, 0.2], [0.1], 0.2)
