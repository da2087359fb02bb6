"""Tabular reinforcement learning on finite MDPs given as arrays (thesis 002, ch. 2).

A finite MDP is ``P[s, a, s']`` (transition probabilities), ``R[s, a]`` (expected reward),
a discount ``gamma`` in [0, 1) and an initial-state distribution ``mu`` (Def. 1 of thesis 002).
Terminal states are absorbing with zero reward, so the discounted formulation covers episodic tasks.

Implemented here:

- the Bellman expectation and optimality operators ``T^pi`` and ``T*`` (Defs. 8 and 12, eqs. 2.15, 2.19);
- exact policy evaluation by a linear solve, ``V^pi = (I - gamma P^pi)^{-1} R^pi`` (eq. 2.17);
- value iteration (Algorithm 1) and policy iteration (Algorithm 2);
- SARSA (Algorithm 3, eq. 2.26) and Q-learning (Algorithm 4, eq. 2.27 with ``max``, not the
  ``arg max`` printed in the thesis: erratum E4), with epsilon-greedy exploration under a GLIE
  schedule (Def. 15) and Robbins-Monro step sizes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from thesis_lib.core.seeding import SeedLike, make_rng


@dataclass(frozen=True, eq=False)
class FiniteMDP:
    """A finite MDP ``(S, A, P, R, mu, gamma)`` (Def. 1 of thesis 002).

    Parameters
    ----------
    P
        ``(S, A, S)`` array, ``P[s, a, s']`` the probability of moving to ``s'``.
    R
        ``(S, A)`` array, the expected reward of taking ``a`` in ``s``.
    gamma
        Discount factor in [0, 1).
    mu
        ``(S,)`` initial-state distribution; default uniform over non-terminal states.
    terminal
        ``(S,)`` boolean mask of absorbing, zero-reward states; default none.
    """

    P: np.ndarray
    R: np.ndarray
    gamma: float
    mu: np.ndarray | None = None
    terminal: np.ndarray | None = None
    _cumulative_P: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        P = np.asarray(self.P, dtype=float)
        R = np.asarray(self.R, dtype=float)
        if P.ndim != 3 or P.shape[0] != P.shape[2]:
            raise ValueError(f"P must have shape (S, A, S), got {P.shape}")
        n_states, n_actions, _ = P.shape
        if R.shape != (n_states, n_actions):
            raise ValueError(f"R must have shape (S, A) = {(n_states, n_actions)}, got {R.shape}")
        if np.any(P < 0) or not np.allclose(P.sum(axis=2), 1.0, atol=1e-10):
            raise ValueError("P[s, a, :] must be a probability distribution for every (s, a)")
        if not 0.0 <= self.gamma < 1.0:
            raise ValueError(f"gamma must lie in [0, 1), got {self.gamma}")
        terminal = (
            np.zeros(n_states, dtype=bool) if self.terminal is None else np.asarray(self.terminal, bool)
        )
        if terminal.shape != (n_states,):
            raise ValueError(f"terminal must have shape ({n_states},), got {terminal.shape}")
        for s in np.flatnonzero(terminal):
            if not (np.allclose(P[s, :, s], 1.0) and np.allclose(R[s], 0.0)):
                raise ValueError(f"terminal state {s} must be absorbing with zero reward")
        if self.mu is None:
            if terminal.all():
                raise ValueError("every state is terminal: give mu explicitly")
            mu = (~terminal).astype(float) / (~terminal).sum()
        else:
            mu = np.asarray(self.mu, dtype=float)
            if mu.shape != (n_states,) or np.any(mu < 0) or not np.isclose(mu.sum(), 1.0):
                raise ValueError(f"mu must be a probability distribution over the {n_states} states")
        for name, value in (("P", P), ("R", R), ("mu", mu), ("terminal", terminal)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        object.__setattr__(self, "_cumulative_P", np.cumsum(P, axis=2))

    @property
    def n_states(self) -> int:
        return self.P.shape[0]

    @property
    def n_actions(self) -> int:
        return self.P.shape[1]

    def sample_next_state(self, s: int, a: int, rng: np.random.Generator) -> int:
        """Draw ``s' ~ P(. | s, a)``."""
        cumulative = self._cumulative_P[s, a]
        return min(int(np.searchsorted(cumulative, rng.random(), side="right")), self.n_states - 1)


def random_mdp(
    n_states: int, n_actions: int, *, gamma: float, seed: SeedLike, branching: int = 3
) -> FiniteMDP:
    """A random finite MDP: each ``(s, a)`` reaches ``branching`` random states with Dirichlet weights,
    rewards are standard normal."""
    if n_states < 1 or n_actions < 1:
        raise ValueError(f"need n_states >= 1 and n_actions >= 1, got {n_states}, {n_actions}")
    if not 1 <= branching <= n_states:
        raise ValueError(f"branching must lie in [1, n_states={n_states}], got {branching}")
    rng = make_rng(seed)
    P = np.zeros((n_states, n_actions, n_states))
    for s in range(n_states):
        for a in range(n_actions):
            successors = rng.choice(n_states, size=branching, replace=False)
            P[s, a, successors] = rng.dirichlet(np.ones(branching))
    R = rng.standard_normal((n_states, n_actions))
    return FiniteMDP(P=P, R=R, gamma=gamma)


# --- policies --------------------------------------------------------------------------------------


def policy_matrix(mdp: FiniteMDP, policy: np.ndarray) -> np.ndarray:
    """A policy as an ``(S, A)`` matrix of action probabilities.

    ``policy`` is either deterministic, an ``(S,)`` array of actions, or stochastic, ``(S, A)``.
    """
    policy = np.asarray(policy)
    S, A = mdp.n_states, mdp.n_actions
    if policy.shape == (S,):
        if not np.issubdtype(policy.dtype, np.integer) or policy.min() < 0 or policy.max() >= A:
            raise ValueError(f"a deterministic policy must hold actions in [0, {A})")
        return np.eye(A)[policy]
    if policy.shape == (S, A):
        if np.any(policy < 0) or not np.allclose(policy.sum(axis=1), 1.0):
            raise ValueError("each row of a stochastic policy must be a probability distribution")
        return policy.astype(float)
    raise ValueError(f"policy must have shape ({S},) or ({S}, {A}), got {policy.shape}")


def greedy_policy(Q: np.ndarray, *, previous: np.ndarray | None = None, atol: float = 1e-12) -> np.ndarray:
    """``pi(s) = argmax_a Q(s, a)`` (eq. 2.21). Ties go to ``previous[s]`` when it is a maximiser
    (this keeps policy iteration from cycling among equally good actions), else to the lowest index."""
    Q = np.asarray(Q, dtype=float)
    policy = np.argmax(Q, axis=1)
    if previous is not None:
        keep = Q[np.arange(len(Q)), previous] >= Q.max(axis=1) - atol
        policy = np.where(keep, previous, policy)
    return policy


# --- Bellman operators and exact evaluation ---------------------------------------------------------


def action_values(mdp: FiniteMDP, V: np.ndarray) -> np.ndarray:
    """``Q(s, a) = R(s, a) + gamma * sum_s' P(s' | s, a) V(s')`` (eq. 2.14, with P(s'|s,a): erratum E1)."""
    return mdp.R + mdp.gamma * mdp.P @ np.asarray(V, dtype=float)


def bellman_optimality(mdp: FiniteMDP, V: np.ndarray) -> np.ndarray:
    """The Bellman optimality operator ``T* V`` (Def. 12, eq. 2.19)."""
    return action_values(mdp, V).max(axis=1)


def bellman_expectation(mdp: FiniteMDP, policy: np.ndarray, V: np.ndarray) -> np.ndarray:
    """The Bellman expectation operator ``T^pi V`` (Def. 8, eq. 2.15)."""
    return np.sum(policy_matrix(mdp, policy) * action_values(mdp, V), axis=1)


def policy_evaluation(mdp: FiniteMDP, policy: np.ndarray) -> np.ndarray:
    """Exact ``V^pi = (I - gamma P^pi)^{-1} R^pi`` by a linear solve (eq. 2.17)."""
    pi = policy_matrix(mdp, policy)
    P_pi = np.einsum("sa,sat->st", pi, mdp.P)
    R_pi = np.sum(pi * mdp.R, axis=1)
    return np.linalg.solve(np.eye(mdp.n_states) - mdp.gamma * P_pi, R_pi)


# --- dynamic programming ----------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class DPResult:
    """Output of value or policy iteration.

    ``values_history[k]`` is the value estimate after ``k`` iterations (row 0 is the start);
    ``policy`` is greedy with respect to the final values.
    """

    values: np.ndarray
    policy: np.ndarray
    values_history: np.ndarray
    converged: bool

    @property
    def n_iterations(self) -> int:
        return len(self.values_history) - 1


def value_iteration(
    mdp: FiniteMDP, *, tol: float = 1e-10, max_iter: int = 100_000, V0: np.ndarray | None = None
) -> DPResult:
    """Value iteration (Algorithm 1 of thesis 002): ``V_{t+1} = T* V_t``, then the greedy policy.

    Stops when ``||V_{t+1} - V_t||_inf <= tol (1 - gamma) / gamma``; by the gamma-contraction of
    ``T*`` the returned values are then within ``tol`` of ``V*`` in the max norm.
    """
    if tol <= 0 or max_iter < 1:
        raise ValueError(f"need tol > 0 and max_iter >= 1, got tol={tol}, max_iter={max_iter}")
    V = np.zeros(mdp.n_states) if V0 is None else np.asarray(V0, dtype=float).copy()
    threshold = tol * (1 - mdp.gamma) / mdp.gamma if mdp.gamma > 0 else np.inf
    history = [V]
    converged = False
    for _ in range(max_iter):
        V_next = bellman_optimality(mdp, V)
        history.append(V_next)
        delta = np.max(np.abs(V_next - V))
        V = V_next
        if delta <= threshold:
            converged = True
            break
    return DPResult(V, greedy_policy(action_values(mdp, V)), np.array(history), converged)


def policy_iteration(
    mdp: FiniteMDP, *, policy0: np.ndarray | None = None, max_iter: int = 10_000
) -> DPResult:
    """Policy iteration (Algorithm 2 of thesis 002): exact evaluation (eq. 2.17), greedy improvement.

    Stops when the improved policy equals the current one; its values are then ``V*``
    (a finite MDP has finitely many deterministic policies, so this happens in finitely many steps).
    """
    policy = np.zeros(mdp.n_states, dtype=int) if policy0 is None else np.asarray(policy0).copy()
    if policy.shape != (mdp.n_states,):
        raise ValueError(
            f"policy0 must be a deterministic policy of shape ({mdp.n_states},), got {policy.shape}"
        )
    policy_matrix(mdp, policy)  # validates the actions
    V = policy_evaluation(mdp, policy)
    history = [V]
    for _ in range(max_iter):
        Q = action_values(mdp, V)
        improved = greedy_policy(Q, previous=policy, atol=1e-12 * max(1.0, np.abs(Q).max()))
        if np.array_equal(improved, policy):
            return DPResult(V, policy, np.array(history), True)
        policy = improved
        V = policy_evaluation(mdp, policy)
        history.append(V)
    return DPResult(V, policy, np.array(history), False)


# --- model-free control -----------------------------------------------------------------------------


def glie_epsilon(scale: float = 1.0) -> Callable[[int], float]:
    """The GLIE schedule ``epsilon_k = min(1, scale / k)`` over episodes ``k = 1, 2, ...``.

    ``scale = 1`` is the ``epsilon = 1/t`` of Def. 15 (thesis 002), with ``t`` read as the episode.
    ``epsilon_k -> 0``, and the sum of ``epsilon_k`` diverges, so every pair is tried infinitely often
    *when every non-terminal state can start an episode* (``mu > 0`` there, as in the grid worlds
    here); a state reached only through several exploratory moves may not be.
    """
    if scale <= 0:
        raise ValueError(f"scale must be > 0, got {scale}")
    return lambda k: min(1.0, scale / k)


def epsilon_greedy_action(q_row: np.ndarray, epsilon: float, rng: np.random.Generator) -> int:
    """With probability ``epsilon`` a uniform action, else a greedy one (ties broken at random)."""
    if rng.random() < epsilon:
        return int(rng.integers(len(q_row)))
    best = np.flatnonzero(q_row == q_row.max())
    return int(best[0] if len(best) == 1 else rng.choice(best))


@dataclass(frozen=True, eq=False)
class TDResult:
    """Output of SARSA or Q-learning: the final ``Q`` and ``Q`` after every ``eval_every`` episodes.

    ``snapshot_episodes[i]`` is the number of episodes completed when ``snapshots[i]`` was taken
    (``0``: the initial table).
    """

    Q: np.ndarray
    snapshots: np.ndarray
    snapshot_episodes: np.ndarray
    steps: int


def sarsa_target(Q: np.ndarray, r: float, s_next: int, a_next: int, gamma: float, done: bool) -> float:
    """SARSA's TD target ``r + gamma Q(s', a')`` (eq. 2.26); ``r`` alone when ``s'`` is terminal."""
    return r if done else r + gamma * Q[s_next, a_next]


def q_learning_target(Q: np.ndarray, r: float, s_next: int, gamma: float, done: bool) -> float:
    """Q-learning's TD target ``r + gamma max_a' Q(s', a')`` (eq. 2.27, ``max`` for the printed
    ``arg max``: erratum E4); ``r`` alone when ``s'`` is terminal."""
    return r if done else r + gamma * Q[s_next].max()


def _td_control(
    mdp: FiniteMDP,
    *,
    bootstrap: str,
    episodes: int,
    seed: SeedLike,
    epsilon: Callable[[int], float],
    alpha_power: float,
    max_steps: int,
    eval_every: int,
) -> TDResult:
    """SARSA (``bootstrap="sarsa"``) or Q-learning (``bootstrap="max"``): the one loop they share.

    The step size of the ``n``-th update of a pair is ``alpha = n^(-alpha_power)``; with
    ``alpha_power`` in (0.5, 1] it satisfies the Robbins-Monro conditions.
    """
    if bootstrap not in {"sarsa", "max"}:
        raise ValueError(f"bootstrap must be 'sarsa' or 'max', got {bootstrap!r}")
    if episodes < 0 or max_steps < 1 or eval_every < 1:
        raise ValueError("need episodes >= 0, max_steps >= 1 and eval_every >= 1")
    if not 0.5 < alpha_power <= 1.0:
        raise ValueError(f"alpha_power must lie in (0.5, 1] (Robbins-Monro), got {alpha_power}")
    rng = make_rng(seed)
    Q = np.zeros((mdp.n_states, mdp.n_actions))
    visits = np.zeros((mdp.n_states, mdp.n_actions), dtype=np.int64)
    snapshots, snapshot_episodes = [Q.copy()], [0]
    steps = 0
    for k in range(1, episodes + 1):
        eps = epsilon(k)
        s = int(rng.choice(mdp.n_states, p=mdp.mu))  # "pick random initial state s"
        a = epsilon_greedy_action(Q[s], eps, rng)
        for _ in range(max_steps):
            if mdp.terminal[s]:
                break
            s_next = mdp.sample_next_state(s, a, rng)
            r = mdp.R[s, a]
            done = bool(mdp.terminal[s_next])
            if bootstrap == "sarsa":  # Algorithm 3: a' is drawn before the update, and used in it
                a_next = epsilon_greedy_action(Q[s_next], eps, rng)
                target = sarsa_target(Q, r, s_next, a_next, mdp.gamma, done)
            else:
                target = q_learning_target(Q, r, s_next, mdp.gamma, done)
            visits[s, a] += 1
            Q[s, a] += visits[s, a] ** (-alpha_power) * (target - Q[s, a])
            if bootstrap == "max":  # Algorithm 4: the next action is drawn after the update
                a_next = epsilon_greedy_action(Q[s_next], eps, rng)
            s, a = s_next, a_next
            steps += 1
        if k % eval_every == 0 or k == episodes:
            snapshots.append(Q.copy())
            snapshot_episodes.append(k)
    return TDResult(Q, np.array(snapshots), np.array(snapshot_episodes), steps)


def sarsa(
    mdp: FiniteMDP,
    *,
    episodes: int,
    seed: SeedLike,
    epsilon: Callable[[int], float] | None = None,
    alpha_power: float = 0.8,
    max_steps: int = 1000,
    eval_every: int = 50,
) -> TDResult:
    """SARSA (Algorithm 3 of thesis 002): on-policy TD control, target ``r + gamma Q(s', a')``
    with ``a'`` drawn from the epsilon-greedy policy of ``Q`` (eq. 2.26).

    ``epsilon`` maps the episode number ``k >= 1`` to the exploration rate; default
    :func:`glie_epsilon` ``(1/k)``.
    """
    return _td_control(
        mdp,
        bootstrap="sarsa",
        episodes=episodes,
        seed=seed,
        epsilon=epsilon or glie_epsilon(),
        alpha_power=alpha_power,
        max_steps=max_steps,
        eval_every=eval_every,
    )


def q_learning(
    mdp: FiniteMDP,
    *,
    episodes: int,
    seed: SeedLike,
    epsilon: Callable[[int], float] | None = None,
    alpha_power: float = 0.8,
    max_steps: int = 1000,
    eval_every: int = 50,
) -> TDResult:
    """Q-learning (Algorithm 4 of thesis 002): off-policy TD control, target
    ``r + gamma max_a' Q(s', a')`` (eq. 2.27, with ``max`` for the printed ``arg max``: erratum E4),
    behaving epsilon-greedily. Arguments as in :func:`sarsa`."""
    return _td_control(
        mdp,
        bootstrap="max",
        episodes=episodes,
        seed=seed,
        epsilon=epsilon or glie_epsilon(),
        alpha_power=alpha_power,
        max_steps=max_steps,
        eval_every=eval_every,
    )


# --- performance metrics of thesis 000 (Ferrante 2007) ----------------------------------------------


def inverse_hitting_times(mdp: FiniteMDP, policy: np.ndarray, horizon: int = 1000) -> np.ndarray:
    """``E[1 / T_s]`` for every start state ``s``: thesis 000 sec. 6.1, reconstructed metric (spec sec. 3.5).

    The thesis measures "the average reward per trial ... by uniformly choosing the starting state
    among the entire state space" but never defines it. The calibrated reconstruction ([R], spec A4):
    a trial from ``s`` earns reward 1 on reaching the goal after ``T_s`` steps, so its average reward
    is ``1 / T_s``; it is 0 when no terminal state is reached within ``horizon`` steps, and a trial
    starting on a terminal state counts 1.

    Computed exactly, not by simulation (A30): with ``Q`` the policy's transitions among the
    non-terminal states and ``b`` its one-step probabilities of entering a terminal state,
    ``P(T_s = t) = (Q^{t-1} b)_s``, so ``E[1/T_s] = sum_{t=1}^{horizon} (Q^{t-1} b)_s / t``. The sum
    is accumulated for all starts at once and stops early once, for every start, the probability of
    not having arrived yet while still able to arrive is below 1e-15 (starts from which no terminal
    state is reachable at all score 0 without being summed). :func:`inverse_hitting_times_of` does the same
    for many
    policies at once, with the same numbers.

    Parameters
    ----------
    mdp
        The MDP; ``mdp.terminal`` marks the goal(s) and must not be empty.
    policy
        Deterministic ``(S,)`` actions (the greedy policy of LSPI or value iteration), or ``(S, A)``.
    horizon
        The cap ``H_eval`` on the trial length [R: 1000].

    Returns
    -------
    numpy.ndarray
        ``(S,)`` array of ``E[1 / T_s]`` in [0, 1].
    """
    return inverse_hitting_times_of(mdp, [policy], horizon)[0]


def inverse_hitting_times_of(mdp: FiniteMDP, policies, horizon: int = 1000) -> np.ndarray:
    """:func:`inverse_hitting_times` of each of ``policies``: ``(K, S)``, row ``k`` for ``policies[k]``.

    The ``K`` chains are stacked into one block-diagonal sparse matrix, so each step of the sum is one
    product for all of them (the per-step cost is Python's, not the arithmetic's). Starts from which
    no terminal state can be reached under their policy score 0 and are dropped before the sum: their
    hitting probabilities are exactly 0 at every step, so dropping them changes no other start's terms,
    and the mass trapped there no longer keeps the sum running to ``horizon``. Every row is summed in
    the same order as alone and each chain stops at its own step, so the rows equal the single-policy
    results bit for bit.
    """
    if not isinstance(horizon, (int, np.integer)) or horizon < 1:
        raise ValueError(f"horizon must be a positive integer, got {horizon!r}")
    if not mdp.terminal.any():
        raise ValueError("the inverse hitting time needs at least one terminal state (mdp.terminal)")
    if len(policies) == 0:
        raise ValueError("policies must hold at least one policy")
    live = ~mdp.terminal
    n, K = int(live.sum()), len(policies)
    blocks, hits = [], []
    for policy in policies:
        P_pi = np.einsum("sa,sat->st", policy_matrix(mdp, policy), mdp.P)
        blocks.append(sp.csr_matrix(P_pi[np.ix_(live, live)]))  # a few successors per state: sparse
        hits.append(P_pi[np.ix_(live, mdp.terminal)].sum(axis=1))  # P(T = t | in state x at t - 1)
    Q, b = sp.block_diag(blocks, format="csr"), np.concatenate(hits)
    keep = _can_hit(Q, b)
    Q, b = Q[keep][:, keep], b[keep]
    block = np.repeat(np.arange(K), n)[keep]  # sorted: each block's kept rows are contiguous
    running = np.isin(np.arange(K), block)  # a chain none of whose starts can hit is done at once
    some = np.flatnonzero(running)
    starts = np.searchsorted(block, some)  # where each of those chains' rows begin
    # columns: P(T = t | start) = (Q^{t-1} b)_start and P(T > t, can still hit | start), advanced together
    mass = np.stack([b, np.asarray(Q.sum(axis=1)).ravel()], axis=1)
    value = np.zeros(len(b))
    counted = running[block]
    for t in range(1, horizon + 1):
        if not running.any():
            break
        value += np.where(counted, mass[:, 0] / t, 0.0)
        left = np.zeros(K)
        left[some] = np.maximum.reduceat(mass[:, 1], starts)
        finished = running & (left < 1e-15)
        if finished.any():
            running &= ~finished
            counted = running[block]
        mass = Q @ mass
    out = np.ones((K, mdp.n_states))
    rows = np.zeros(K * n)
    rows[keep] = value
    out[:, live] = rows.reshape(K, n)
    return out


def _can_hit(Q: sp.csr_matrix, b: np.ndarray) -> np.ndarray:
    """Which states of the sub-stochastic chain ``Q`` can reach a terminal state at all: those with
    ``b > 0``, then every state with an edge into the set, until it stops growing."""
    edges = (Q != 0).astype(float)
    can = b > 0
    while True:
        grown = can | (edges @ can > 0)
        if (grown == can).all():
            return can
        can = grown


def mean_inverse_hitting_time(mdp: FiniteMDP, policy: np.ndarray, *, horizon: int = 1000) -> float:
    """``perf(pi) = (1/|S|) sum_s E[1 / T_s]``, the mean of :func:`inverse_hitting_times` over all states.

    Thesis 000 sec. 6.1, reconstructed metric (spec sec. 3.5, A4, A30): the "average reward per trial"
    with uniformly random starts over the entire state space (a start on the goal counts 1), computed
    exactly. Under the reconstructed layout the optimal policy scores 0.071 for the goal (11, 30),
    against the thesis's "Optimal is 0.075" (spec sec. 8.1). :func:`inverse_hitting_times_of` gives
    many policies' values at once.
    """
    return float(np.mean(inverse_hitting_times(mdp, policy, horizon)))


def mean_discounted_return(mdp: FiniteMDP, policy: np.ndarray) -> float:
    """``(1/|S|) sum_s V^pi(s)``, exact (:func:`policy_evaluation`): the secondary metric of spec sec. 3.5.

    Thesis 000 does not report it; with +1 on entering the goal ([R], A3) it equals the mean of
    ``E[gamma^(T_s - 1)]`` over all states, the goal contributing ``V = 0``.
    """
    return float(np.mean(policy_evaluation(mdp, policy)))
