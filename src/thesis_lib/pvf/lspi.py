"""Least-squares policy iteration, LSPI, with LSTD-Q (thesis 000, Ferrante 2007, sec. 2.1.4 and Algorithm 5).

LSPI is the control phase of representation policy iteration (RPI, Algorithm 5 of thesis 000): given a
fixed batch of transitions and a basis ``phi(s, a)`` (proto-value functions in Part I of the book), it
alternates a greedy policy ``pi(s) = argmax_a phi(s, a)^T w`` with LSTD-Q, the least-squares fixed point
``A w = b`` of the projected Bellman operator ``T_pi`` (eqs. 2.11 and 2.12), until the weights stop moving.

Conventions (spec sec. 1 and 2.2):

- ``features`` is a dense ``(S * A, K)`` matrix ``Phi``; row ``s * A + a`` is ``phi(s, a)``, so that
  ``Q_hat = Phi w`` and ``Q_hat.reshape(S, A)[s, a] = phi(s, a)^T w``.
- A batch is five arrays of length ``n``: ``s``, ``a`` (int), ``r`` (float), ``s_next`` (int) and
  ``terminal`` (bool, ``s_next`` is terminal). The next-state term of a terminal transition is zeroed
  (``Q_hat(terminal, .) := 0``, spec A3), so the features of terminal states never enter the fixed point.
- The batch is first reduced to its sufficient statistics, which do not depend on the policy: the visit
  counts ``c(s, a)``, the reward sums ``rho(s, a)`` and the non-terminal successor counts
  ``M[(s, a), s']``. The sample LSTD-Q matrices are then
  ``A = Phi^T diag(c) Phi - gamma Phi^T M Phi_pi + ridge I`` and ``b = Phi^T rho``, with
  ``Phi_pi[s'] = phi(s', pi(s'))``: exactly the per-sample sums of sec. 2.1.4, in ``O(|S| |A| K^2)`` per
  policy instead of ``O(n K^2)``. Dividing by ``n`` gives eq. 2.12 for the empirical model, with
  ``mu`` the empirical state-action frequencies.

Implemented here: :func:`lstdq` (samples), :func:`lstdq_exact` (eq. 2.12 in a known MDP, what the
samples estimate), :func:`lspi` with :class:`LSPIConfig` and :class:`LSPIResult`, the cycle detector
:func:`detect_cycle` ("oscillating value functions", Figs 6.28 and 6.31), the Bellman residual
:func:`bellman_residual` (the Objective-2 loss of sec. 4.2.4) and the operational transfer metrics of spec
sec. 2.11 (:func:`transfer_metrics`, :func:`pad_curve`, :func:`learning_speed`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from thesis_lib.core.config import parameters_docstring, setting, validate
from thesis_lib.core.seeding import SeedLike, make_rng
from thesis_lib.rl.tabular import FiniteMDP, policy_matrix

#: Relative tolerance of greedy ties: ``a`` is a maximiser of ``Q[s]`` when
#: ``Q[s, a] >= max(Q[s]) - TIE_RTOL * max(1, max |Q|)``.
TIE_RTOL = 1e-12

#: ``A`` is solved directly when its 2-norm condition number is below this (``1 / machine epsilon``);
#: above it, or when the direct solve fails, least squares is used instead (spec A10).
MAX_CONDITION = 1.0 / np.finfo(float).eps

INITS = ("normal", "zeros")
TIE_BREAKS = ("lowest", "previous")


# --- features, samples and greedy policies -----------------------------------------------------------


def _check_features(features, n_actions: int) -> tuple[np.ndarray, int]:
    """``features`` as a float ``(S * A, K)`` array, and ``S``."""
    features = np.asarray(features, dtype=float)
    if features.ndim != 2 or features.shape[1] < 1:
        raise ValueError(f"features must have shape (S * A, K) with K >= 1, got {features.shape}")
    if n_actions < 1 or features.shape[0] == 0 or features.shape[0] % n_actions:
        raise ValueError(
            f"features has {features.shape[0]} rows, not a positive multiple of n_actions={n_actions}"
        )
    if not np.isfinite(features).all():
        raise ValueError("features must be finite")
    return features, features.shape[0] // n_actions


def _check_samples(s, a, r, s_next, terminal, sample_weight, n_states: int, n_actions: int):
    """The batch as validated arrays ``(s, a, r, s_next, terminal, weight)``."""
    s, a, s_next = np.asarray(s), np.asarray(a), np.asarray(s_next)
    r, terminal = np.asarray(r, dtype=float), np.asarray(terminal)
    n = len(s)
    arrays = {"s": s, "a": a, "r": r, "s_next": s_next, "terminal": terminal}
    for name, value in arrays.items():
        if value.shape != (n,):
            raise ValueError(f"{name} must have shape ({n},) like s, got {value.shape}")
    if n == 0:
        raise ValueError("the batch is empty")
    for name, value, bound in (("s", s, n_states), ("a", a, n_actions), ("s_next", s_next, n_states)):
        if not np.issubdtype(value.dtype, np.integer) or value.min() < 0 or value.max() >= bound:
            raise ValueError(f"{name} must hold integers in [0, {bound})")
    if terminal.dtype != bool:
        raise ValueError(f"terminal must be boolean, got dtype {terminal.dtype}")
    if not np.isfinite(r).all():
        raise ValueError("r must be finite")
    if sample_weight is None:
        weight = np.ones(n)
    else:
        weight = np.asarray(sample_weight, dtype=float)
        if weight.shape != (n,) or not np.isfinite(weight).all() or np.any(weight < 0):
            raise ValueError(f"sample_weight must be {n} finite non-negative numbers")
    return s.astype(np.int64), a.astype(np.int64), r, s_next.astype(np.int64), terminal, weight


def linear_q(features, n_actions: int, w) -> np.ndarray:
    """``Q_hat(s, a) = phi(s, a)^T w`` (sec. 2.1.4) as an ``(S, A)`` table."""
    features, n_states = _check_features(features, n_actions)
    return (features @ np.asarray(w, dtype=float)).reshape(n_states, n_actions)


def greedy_actions(q, *, previous=None, rtol: float = TIE_RTOL) -> np.ndarray:
    """``pi(s) = argmax_a Q(s, a)`` for an ``(S, A)`` table (eq. 2.5).

    Actions within ``rtol * max(1, max |Q|)`` of the row maximum tie; a tie goes to ``previous[s]``
    when given and among the maximisers, else to the lowest action index.
    """
    q = np.asarray(q, dtype=float)
    slack = rtol * max(1.0, float(np.abs(q).max()))
    maximisers = q >= q.max(axis=1, keepdims=True) - slack
    policy = np.argmax(maximisers, axis=1)  # the first True: the lowest maximising action
    if previous is not None:
        previous = np.asarray(previous)
        policy = np.where(maximisers[np.arange(len(q)), previous], previous, policy)
    return policy


def _policy_features(features: np.ndarray, n_actions: int, policy) -> np.ndarray:
    """``Phi_pi``, shape ``(S, K)``: row ``s'`` is ``sum_a' pi(a' | s') phi(s', a')`` (the inner sum of eq.
    2.11).

    ``policy`` is deterministic, ``(S,)`` actions, or stochastic, ``(S, A)`` probabilities.
    """
    n_states = features.shape[0] // n_actions
    per_state = features.reshape(n_states, n_actions, -1)
    policy = np.asarray(policy)
    if policy.shape == (n_states,):
        if not np.issubdtype(policy.dtype, np.integer) or policy.min() < 0 or policy.max() >= n_actions:
            raise ValueError(f"a deterministic policy must hold actions in [0, {n_actions})")
        return per_state[np.arange(n_states), policy]
    if policy.shape == (n_states, n_actions):
        if np.any(policy < 0) or not np.allclose(policy.sum(axis=1), 1.0):
            raise ValueError("each row of a stochastic policy must be a probability distribution")
        return np.einsum("sa,sak->sk", policy, per_state)
    raise ValueError(f"policy must have shape ({n_states},) or ({n_states}, {n_actions}), got {policy.shape}")


# --- LSTD-Q ------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _Moments:
    """The policy-independent parts of the sample LSTD-Q system (sec. 2.1.4).

    ``gram = Phi^T diag(c) Phi`` (K, K), ``successor = Phi^T M`` (K, S) and ``b = Phi^T rho`` (K,).
    """

    gram: np.ndarray
    successor: np.ndarray
    b: np.ndarray


def _sample_moments(features: np.ndarray, n_actions: int, s, a, r, s_next, terminal, weight) -> _Moments:
    n_pairs, n_states = features.shape[0], features.shape[0] // n_actions
    sa = s * n_actions + a
    counts = np.bincount(sa, weights=weight, minlength=n_pairs)  # c(s, a)
    reward_sums = np.bincount(sa, weights=weight * r, minlength=n_pairs)  # rho(s, a)
    live = ~terminal  # terminal transitions have no next-state term (spec A3)
    successors = sparse.coo_matrix(  # M[(s, a), s'], duplicates summed
        (weight[live], (sa[live], s_next[live])), shape=(n_pairs, n_states)
    ).tocsr()
    return _Moments(
        gram=features.T @ (counts[:, None] * features),
        successor=np.asarray(successors.T @ features).T,
        b=features.T @ reward_sums,
    )


def _solve(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, dict]:
    """``A w = b`` by a direct solve, or by least squares when ``A`` is numerically singular (spec A10)."""
    singular_values = np.linalg.svd(A, compute_uv=False)
    smallest = singular_values[-1]
    condition = float(singular_values[0] / smallest) if smallest > 0 else float("inf")
    w = None
    if condition < MAX_CONDITION:
        try:
            w = np.linalg.solve(A, b)
        except np.linalg.LinAlgError:
            w = None
        if w is not None and not np.isfinite(w).all():
            w = None
    solver = "solve"
    if w is None:
        w = np.linalg.lstsq(A, b, rcond=None)[0]  # the minimum-norm least-squares solution
        solver = "lstsq"
    return w, {"condition_number": condition, "solver": solver}


def _solve_lstdq(moments: _Moments, next_features: np.ndarray, gamma: float, ridge: float):
    A = moments.gram - gamma * (moments.successor @ next_features)
    A[np.diag_indices_from(A)] += ridge
    return _solve(A, moments.b)


def lstdq(
    features,
    n_actions: int,
    s,
    a,
    r,
    s_next,
    terminal,
    policy,
    gamma: float,
    *,
    ridge: float = 1e-6,
    sample_weight=None,
) -> tuple[np.ndarray, dict]:
    """Sample LSTD-Q: the weights ``w`` of ``Q_hat^pi = Phi w`` from a batch (thesis 000, sec. 2.1.4).

    Solves ``A w = b`` with the sample estimates of eq. 2.12,

    ``A = sum_i phi(s_i, a_i) [phi(s_i, a_i) - gamma (1 - term_i) phi(s'_i, pi(s'_i))]^T + ridge I``,
    ``b = sum_i phi(s_i, a_i) r_i``,

    computed through the batch's counts (module docstring), and falls back to least squares when ``A``
    is numerically singular (spec A10).

    Parameters
    ----------
    features : array-like, shape (S * A, K)
        ``Phi``; row ``s * A + a`` is ``phi(s, a)``.
    n_actions : int
        ``A``.
    s, a, r, s_next, terminal : array-like, shape (n,)
        The batch: states, actions (int), rewards (float), next states (int), and whether the next state
        is terminal (bool; its next-state term is then zeroed).
    policy : array-like, shape (S,) or (S, A)
        The evaluated policy ``pi``: actions, or action probabilities (the ``sum_a' pi(a', s')`` of
        eq. 2.11).
    gamma : float
        Discount factor in [0, 1).
    ridge : float, optional
        Added to the diagonal of ``A`` (spec A10); ``0`` gives the plain estimate.
    sample_weight : array-like, shape (n,), optional
        Non-negative weights of the transitions in the sums (default 1 each); weighting every
        ``(s, a, s')`` by ``P(s' | s, a)`` turns the sums into the model-based ones of :func:`lstdq_exact`.

    Returns
    -------
    w : ndarray, shape (K,)
    info : dict
        ``condition_number`` (2-norm condition number of ``A``, ridge included) and ``solver``
        (``"solve"`` or ``"lstsq"``).
    """
    features, n_states = _check_features(features, n_actions)
    _check_discount(gamma, ridge)
    batch = _check_samples(s, a, r, s_next, terminal, sample_weight, n_states, n_actions)
    moments = _sample_moments(features, n_actions, *batch)
    return _solve_lstdq(moments, _policy_features(features, n_actions, policy), gamma, ridge)


def _check_discount(gamma: float, ridge: float) -> None:
    if not 0.0 <= gamma < 1.0:
        raise ValueError(f"gamma must lie in [0, 1), got {gamma}")
    if not (np.isfinite(ridge) and ridge >= 0):
        raise ValueError(f"ridge must be a finite number >= 0, got {ridge}")


def lstdq_exact(mdp: FiniteMDP, features, policy, *, weights=None) -> tuple[np.ndarray, dict]:
    """The LSTD-Q fixed point in a known MDP: eq. 2.12 of thesis 000, what :func:`lstdq` estimates.

    Solves ``(Phi^T Delta_mu (Phi - gamma P Pi_pi Phi)) w = Phi^T Delta_mu R``, with ``P`` the
    ``(S A, S)`` transition matrix, ``Pi_pi`` the ``(S, S A)`` policy matrix and ``Delta_mu = diag(mu)``.
    Transitions into terminal states of ``mdp`` have no next-state term, as in :func:`lstdq`
    (``Q_hat(terminal, .) := 0``). No ridge is added; a numerically singular system is solved by least
    squares (spec A10).

    Parameters
    ----------
    mdp : FiniteMDP
        The model; its ``gamma`` is the discount.
    features : array-like, shape (S * A, K)
        ``Phi``, row ``s * A + a``.
    policy : array-like, shape (S,) or (S, A)
        The evaluated policy.
    weights : array-like, shape (S * A,) or (S, A), optional
        ``mu(s, a) >= 0``; default uniform over the pairs of non-terminal states (sum 1). The sample
        system of :func:`lstdq` with ``n`` samples is ``n`` times this one with ``mu`` the empirical
        frequencies.

    Returns
    -------
    w : ndarray, shape (K,)
    info : dict
        ``condition_number`` and ``solver``, as in :func:`lstdq`.
    """
    features, n_states = _check_features(features, mdp.n_actions)
    if n_states != mdp.n_states:
        raise ValueError(
            f"features has {features.shape[0]} rows, expected S * A = {mdp.n_states * mdp.n_actions}"
        )
    if weights is None:
        mu = np.repeat((~mdp.terminal).astype(float), mdp.n_actions)
        mu /= mu.sum()
    else:
        mu = np.asarray(weights, dtype=float).reshape(-1)
        if mu.shape != (features.shape[0],) or not np.isfinite(mu).all() or np.any(mu < 0):
            raise ValueError(f"weights must be {features.shape[0]} finite non-negative numbers")
    live_P = (mdp.P * ~mdp.terminal[None, None, :]).reshape(-1, n_states)  # no bootstrap from terminal states
    next_features = live_P @ _policy_features(features, mdp.n_actions, policy)  # P Pi_pi Phi
    weighted = mu[:, None] * features  # Delta_mu Phi
    A = weighted.T @ (features - mdp.gamma * next_features)
    return _solve(A, weighted.T @ mdp.R.reshape(-1))


# --- LSPI --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class LSPIConfig:
    """Settings of :func:`lspi` (thesis 000, sec. 2.1.4 and Algorithm 5; spec sec. 2.2 and 5).

    ``init="zeros"`` makes the first greedy policy "always action 0"; ``tie_break="previous"`` gives
    a greedy tie to the previous iteration's action when it is among the maximisers (to the lowest
    index otherwise). Bad values raise ``ValueError`` naming the field and what it allows; each
    field's provenance is listed below.
    """

    gamma: float = setting(
        0.9,
        "REC §5.2",
        "discount factor in [0, 1) (the thesis gives 0.9 for value iteration, sec. 6.1.1; "
        "LSPI's is not stated)",
        low=0.0,
        high=1.0,
        high_open=True,
    )
    tol: float = setting(
        1e-3,
        "THESIS §6.1.1",
        "eps_lspi > 0: LSPI stops when ||w_new - w||_2 < tol (Algorithm 5, step 6; "
        '"parameter for LSPI: 0.001")',
        low=0.0,
        low_open=True,
    )
    max_iter: int = setting(
        16,
        "THESIS §6.1.1",
        'iteration cap ("Max iterations for LSPI: 16"; "not able to converge in 16 iterations")',
        integer=True,
        low=1,
    )
    ridge: float = setting(
        1e-6,
        "REC A10",
        "added to the diagonal of A (>= 0); a singular A falls back to least squares",
        low=0.0,
    )
    init: str = setting(
        "normal",
        "AMBIG A9",
        'w0: "normal", standard normal from the run\'s seed (Algorithm 5\'s "random vector"), or "zeros"',
        choices=INITS,
    )
    tie_break: str = setting(
        "lowest",
        "REC §2.2",
        'greedy ties go to the "lowest" action index, or to the "previous" '
        "iteration's action when it is among the maximisers",
        choices=TIE_BREAKS,
    )

    def __post_init__(self) -> None:
        validate(self)


LSPIConfig.__doc__ = parameters_docstring(LSPIConfig)


@dataclass(frozen=True, eq=False)
class LSPIResult:
    """Output of :func:`lspi`: every iterate of Algorithm 5's control phase.

    Attributes
    ----------
    weights : ndarray, shape (n_iterations + 1, K)
        ``weights[0]`` is ``w0``; ``weights[i]`` the LSTD-Q solution of iteration ``i``.
    policies : ndarray, shape (n_iterations, S)
        ``policies[i - 1]`` is the greedy policy of ``weights[i]``, the one iteration ``i`` hands on (and
        whose performance the learning curves plot, spec A5).
    converged : bool
        Whether ``||w_i - w_{i-1}||_2 < tol`` was reached.
    converged_at : int or None
        The 1-based iteration ``i`` at which it was ("LSPI converged in i iterations").
    condition_numbers : ndarray, shape (n_iterations,)
        The condition number of ``A`` at each iteration (spec A10).
    solvers : tuple of str
        ``"solve"`` or ``"lstsq"`` at each iteration.
    cycle : int or None
        Without convergence, the period ``p >= 2`` of the final policies when they repeat
        (:func:`detect_cycle`); ``2`` is the "oscillating value functions" of Figs 6.28 and 6.31.
    """

    weights: np.ndarray
    policies: np.ndarray
    converged: bool
    converged_at: int | None
    condition_numbers: np.ndarray
    solvers: tuple[str, ...]
    cycle: int | None

    @property
    def n_iterations(self) -> int:
        return len(self.policies)

    @property
    def final_weights(self) -> np.ndarray:
        return self.weights[-1]

    @property
    def final_policy(self) -> np.ndarray:
        return self.policies[-1]

    @property
    def step_norms(self) -> np.ndarray:
        """``||w_i - w_{i-1}||_2`` for ``i = 1..n_iterations``, the quantity of the stopping rule."""
        return np.linalg.norm(np.diff(self.weights, axis=0), axis=1)

    def q_values(self, features, n_actions: int, iteration: int | None = None) -> np.ndarray:
        """``Q_hat = Phi w_i`` as an ``(S, A)`` table; ``iteration`` indexes ``weights`` (``0``: ``w0``;
        default the last)."""
        w = self.weights[-1 if iteration is None else iteration]
        return linear_q(features, n_actions, w)

    def state_values(self, features, n_actions: int, iteration: int | None = None) -> np.ndarray:
        """``V_hat(s) = max_a Q_hat(s, a)``, shape ``(S,)``; ``iteration`` as in :meth:`q_values`."""
        return self.q_values(features, n_actions, iteration).max(axis=1)


def detect_cycle(policies) -> int | None:
    """The period ``p >= 2`` with which the last policies repeat, or ``None``.

    ``p`` is the smallest period such that the last ``2 p`` policies are two equal blocks of ``p``;
    when it is ``1`` (the policy stopped changing) or no period fits, the answer is ``None``. Since an
    LSTD-Q solution is a function of the evaluated policy, the weights then repeat with the same period
    (a 2-cycle: LSPI "oscillates" between two value functions, Figs 6.28 and 6.31 of thesis 000).

    Parameters
    ----------
    policies : array-like, shape (n, S)
        Successive deterministic policies.
    """
    policies = np.asarray(policies)
    n = len(policies)
    for period in range(1, n // 2 + 1):
        if all(np.array_equal(policies[n - 1 - j], policies[n - 1 - j - period]) for j in range(period)):
            return period if period >= 2 else None
    return None


def lspi(
    features,
    n_actions: int,
    s,
    a,
    r,
    s_next,
    terminal,
    config: LSPIConfig = LSPIConfig(),
    *,
    seed: SeedLike | None,
    sample_weight=None,
) -> LSPIResult:
    """Least-squares policy iteration on a batch (thesis 000, sec. 2.1.4; Algorithm 5, steps 4-5).

    ``w <- w0``; then, for ``i = 1..max_iter``: ``pi(s) = argmax_a phi(s, a)^T w``; ``w_new`` from
    LSTD-Q for ``pi`` (eq. 2.12 estimated from the batch, :func:`lstdq`); stop when
    ``||w_new - w||_2 < tol``; ``w <- w_new``.

    Parameters
    ----------
    features, n_actions, s, a, r, s_next, terminal, sample_weight
        Basis and batch, as in :func:`lstdq`. The batch is reduced to its counts once.
    config : LSPIConfig
        Discount, tolerance, iteration cap, ridge, initialisation and tie-breaking.
    seed : int, SeedSequence or Generator
        Seeds ``w0 ~ N(0, I)`` when ``config.init == "normal"`` (spec A9); unused, and may be ``None``,
        with ``init="zeros"``.

    Returns
    -------
    LSPIResult
    """
    features, n_states = _check_features(features, n_actions)
    batch = _check_samples(s, a, r, s_next, terminal, sample_weight, n_states, n_actions)
    moments = _sample_moments(features, n_actions, *batch)
    n_features = features.shape[1]
    if config.init == "normal":
        w = make_rng(seed).standard_normal(n_features)
    else:
        w = np.zeros(n_features)

    weights, policies, conditions, solvers = [w], [], [], []
    policy = greedy_actions(linear_q(features, n_actions, w))
    converged_at = None
    for iteration in range(1, config.max_iter + 1):
        next_features = _policy_features(features, n_actions, policy)
        w_new, info = _solve_lstdq(moments, next_features, config.gamma, config.ridge)
        previous = policy if config.tie_break == "previous" else None
        policy_new = greedy_actions(linear_q(features, n_actions, w_new), previous=previous)
        weights.append(w_new)
        policies.append(policy_new)
        conditions.append(info["condition_number"])
        solvers.append(info["solver"])
        if np.linalg.norm(w_new - w) < config.tol:
            converged_at = iteration
            break
        w, policy = w_new, policy_new

    converged = converged_at is not None
    return LSPIResult(
        weights=np.array(weights),
        policies=np.array(policies),
        converged=converged,
        converged_at=converged_at,
        condition_numbers=np.array(conditions),
        solvers=tuple(solvers),
        cycle=None if converged else detect_cycle(policies),
    )


# --- evaluation in a known MDP -----------------------------------------------------------------------


def bellman_residual(mdp: FiniteMDP, features, w, policy=None) -> float:
    """The squared Bellman residual ``||Q_hat - T_pi Q_hat||_2^2`` in a known MDP (eq. 2.11; sec. 4.2.4).

    ``Q_hat = Phi w`` and ``(T_pi Q)(s, a) = R(s, a) + gamma sum_s' P(s' | s, a) sum_a' pi(a' | s') Q(s',
    a')``
    (eq. 2.11), with ``Q_hat(terminal, .) := 0`` inside ``T_pi`` as in :func:`lstdq`. The squared
    differences are summed, unweighted, over the pairs of non-terminal states: terminal pairs are not
    learned (their value is 0 by convention) and the thesis's ``||.||^2`` names no weighting.

    Parameters
    ----------
    mdp : FiniteMDP
        The (target) task.
    features : array-like, shape (S * A, K)
    w : array-like, shape (K,)
    policy : array-like, shape (S,) or (S, A), optional
        ``pi``; default the greedy policy of ``Q_hat`` (:func:`greedy_actions`, lowest-index ties), which
        makes this the optimality residual ``||Q_hat - T* Q_hat||^2`` restricted to non-terminal states.
    """
    q = linear_q(features, mdp.n_actions, w)
    if q.shape[0] != mdp.n_states:
        raise ValueError(f"features has {q.size} rows, expected S * A = {mdp.n_states * mdp.n_actions}")
    if policy is None:
        policy = greedy_actions(q)
    live = ~mdp.terminal
    next_values = np.sum(policy_matrix(mdp, policy) * q, axis=1) * live
    residual = q - (mdp.R + mdp.gamma * mdp.P @ next_values)
    return float(np.sum(residual[live] ** 2))


# --- operational transfer metrics (spec sec. 2.11) ------------------------------------------------------


def pad_curve(values, length: int) -> np.ndarray:
    """A per-iteration curve of ``length`` points: ``values`` followed by its last value (spec sec. 2.11).

    A run that converged at iteration ``i < length`` keeps its final performance for the remaining
    iterations.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim != 1 or len(values) == 0:
        raise ValueError(f"values must be a non-empty 1-D sequence, got shape {values.shape}")
    if len(values) > length:
        raise ValueError(f"values has {len(values)} points, more than length={length}")
    return np.concatenate([values, np.full(length - len(values), values[-1])])


def learning_speed(curve, optimum: float, *, delta: float = 0.05) -> int | None:
    """``tau_delta = min{i : p(i) >= (1 - delta) p*}``, 1-based, or ``None`` if never (spec sec. 2.11)."""
    curve = np.asarray(curve, dtype=float)
    if not 0.0 <= delta < 1.0:
        raise ValueError(f"delta must lie in [0, 1), got {delta}")
    hits = np.flatnonzero(curve >= (1.0 - delta) * optimum)
    return int(hits[0]) + 1 if len(hits) else None


def transfer_metrics(curve, baseline, optimum: float, *, delta: float = 0.05) -> dict:
    """Operational metrics of transfer between two learning curves (spec sec. 2.11, [R]; thesis 000 sec.
    4.1.3).

    Parameters
    ----------
    curve, baseline : array-like, shape (n,)
        Per-iteration performance ``p_t(i)`` with transfer and ``p_b(i)`` of the baseline, ``i = 1..n``,
        each padded with its last value after convergence (:func:`pad_curve`).
    optimum : float
        ``p*``, the optimal performance (assumed > 0, as for the spec's performance measure).
    delta : float, optional
        The slack of the learning speed.

    Returns
    -------
    dict
        ``jumpstart`` ``p_t(1) - p_b(1)`` (Objective 3), ``asymptotic_gain`` ``p_t(n) - p_b(n)``
        (Objective 2), ``learning_speed`` and ``baseline_learning_speed`` (``tau_delta`` of each curve, or
        ``None``; Objective 1) and ``area_ratio`` ``sum p_t / sum p_b`` (``inf`` or ``nan`` when
        ``sum p_b = 0``).
    """
    curve, baseline = np.asarray(curve, dtype=float), np.asarray(baseline, dtype=float)
    if curve.ndim != 1 or len(curve) == 0 or curve.shape != baseline.shape:
        raise ValueError(
            f"curve and baseline must be non-empty 1-D and of one length, got {curve.shape}, {baseline.shape}"
        )
    area_t, area_b = float(curve.sum()), float(baseline.sum())
    if area_b != 0:
        area_ratio = area_t / area_b
    else:
        area_ratio = float("nan") if area_t == 0 else float(np.copysign(np.inf, area_t))
    return {
        "jumpstart": float(curve[0] - baseline[0]),
        "asymptotic_gain": float(curve[-1] - baseline[-1]),
        "learning_speed": learning_speed(curve, optimum, delta=delta),
        "baseline_learning_speed": learning_speed(baseline, optimum, delta=delta),
        "area_ratio": area_ratio,
    }
