"""Graphs of an MDP built from samples: thesis 000 (Ferrante 2007), ch. 5, Algorithms 6-13.

Every function works on plain arrays: samples are integer arrays ``s``, ``a``, ``s_next`` (and a
float array ``r``) of one length; a model is ``T_hat[s, a, s']`` and ``R_hat[s, a]``; a graph is a
square weight matrix. State-action nodes are indexed ``sa = s * n_actions + a``.

The pieces, in the order of the pipeline of spec sec. 2.9:

- :func:`estimate_model` -- EstimateModel, counts of ``(s, a, s')`` row-normalised (Algs 9-13 step 2);
- :func:`optimal_policy` -- value iteration on the estimated model (Algs 9-13 step 3, "dynamic
  programming", gamma = 0.9);
- :func:`epsilon_greedy` -- EpsPolicy, ``pi_eps(a|s) = eps/|A| + (1 - eps) 1[a = pi*(s)]`` (Algs 9-13
  step 4; ``eps = 1`` is the random walk of the domain PVFs);
- :func:`state_chain` and :func:`state_action_chain` -- the one-step Markov chains under a policy
  (sec. 5.2.2 / Alg. 10 step 5, and sec. 5.3.3 / Alg. 13 step 5);
- :func:`count_walk` -- the empirical random-walk matrix of Alg. 7 (sec. 5.2.2);
- :func:`distance_graph` -- the Gaussian distance kernel of Alg. 6 (sec. 5.2.1);
- :func:`multi_step` -- one-step, t-step (Algs 8, 10), time-averaged (Alg. 11) and gamma-discounted
  (Algs 12, 13) graphs;
- :func:`symmetrize` -- "G <- GG'" (the last step of Algs 7-13) and its variants (spec A7);
- :class:`GraphConfig` and :func:`build_graph` -- the whole construction from a configuration.

Choices the thesis leaves open are marked [R] (a reconstruction; spec sec. 5.2 and sec. 6).
"""

from __future__ import annotations

import numbers
import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
from scipy.spatial.distance import cdist

from thesis_lib.core.config import check_value, is_int, parameters_docstring, setting, validate
from thesis_lib.rl.tabular import FiniteMDP, action_values, value_iteration

NODES = ("state", "state_action")
GRAPHS = ("distance", "random_walk", "model")
STEP_KINDS = ("one_step", "t_step", "averaged", "discounted")
SYMMETRIZE_MODES = ("prod", "sum", "none")
GOAL_IN_MODEL = ("ordinary", "absorbing")
METRICS = ("euclidean", "manhattan")

#: Actions whose value is within ``TIE_RTOL * max(1, max |Q|)`` of the best count as tied in
#: :func:`optimal_policy`; ties go to the lowest action index [R] (spec sec. 2.2).
TIE_RTOL = 1e-8


def _index_array(values, n: int, name: str) -> np.ndarray:
    array = np.asarray(values)
    if array.ndim != 1:
        raise ValueError(f"{name} must be a 1-D array, got shape {array.shape}")
    if len(array) and not np.issubdtype(array.dtype, np.integer):
        raise ValueError(f"{name} must hold integers, got dtype {array.dtype}")
    array = array.astype(np.int64, copy=False)
    if len(array) and (array.min() < 0 or array.max() >= n):
        raise ValueError(f"{name} must lie in [0, {n}), got values in [{array.min()}, {array.max()}]")
    return array


def _check_goal(goal: int | None, n_states: int) -> int | None:
    if goal is None:
        return None
    if not is_int(goal) or not 0 <= goal < n_states:
        raise ValueError(f"goal must be a state index in [0, {n_states}), got {goal!r}")
    return int(goal)


def _square(G, name: str = "G"):
    """``G`` as a float CSR matrix (sparse input) or a float ndarray, after checking it is square."""
    G = sp.csr_matrix(G, dtype=float) if sp.issparse(G) else np.asarray(G, dtype=float)
    if G.ndim != 2 or G.shape[0] != G.shape[1]:
        raise ValueError(f"{name} must be a square matrix, got shape {G.shape}")
    return G


# --- the estimated model and the policies on it --------------------------------------------------------


def estimate_model(
    s,
    a,
    s_next,
    r,
    n_states: int,
    n_actions: int,
    *,
    goal: int | None = None,
    goal_in_model: str = "ordinary",
) -> tuple[np.ndarray, np.ndarray]:
    """EstimateModel (thesis 000, Algs 9-13 step 2; spec sec. 2.8): the maximum-likelihood model.

    ``T_hat(s'|s, a) = count(s, a, s') / count(s, a)`` and ``R_hat(s, a)`` the mean reward of the
    samples of ``(s, a)``.

    Parameters
    ----------
    s, a, s_next
        Integer arrays of one length: the samples' states, actions and next states.
    r
        Float array of rewards, same length; ``None`` gives ``R_hat = 0`` (enough for graphs that
        need no policy, ``epsilon = 1``).
    n_states, n_actions
        ``|S|`` and ``|A|``.
    goal
        The goal state; needed only by ``goal_in_model="absorbing"``.
    goal_in_model
        ``"ordinary"`` (default [R], spec A11): the goal is estimated from its samples like any other
        state (the collection walk passes through it). ``"absorbing"``: the goal's rows are replaced by
        a self-loop with zero reward (the variant of spec A11, pilot batches 4-5).

    Returns
    -------
    T_hat : numpy.ndarray
        ``(S, A, S)``, every row ``T_hat[s, a]`` a probability distribution. A pair with no sample
        gets a self-loop ``T_hat(s|s, a) = 1`` [R] (spec A11); never a uniform "restart" row, which
        destroys every configuration in the pilot (spec sec. 8.2, take-away 5).
    R_hat : numpy.ndarray
        ``(S, A)``; 0 for pairs with no sample.
    """
    check_value("goal_in_model", goal_in_model, {"choices": GOAL_IN_MODEL})
    if not (is_int(n_states) and is_int(n_actions)) or n_states < 1 or n_actions < 1:
        raise ValueError(f"need integers n_states >= 1 and n_actions >= 1, got {n_states!r}, {n_actions!r}")
    s = _index_array(s, n_states, "s")
    a = _index_array(a, n_actions, "a")
    s_next = _index_array(s_next, n_states, "s_next")
    if not len(s) == len(a) == len(s_next):
        raise ValueError(f"s, a and s_next must have one length, got {len(s)}, {len(a)}, {len(s_next)}")
    if r is not None:
        r = np.asarray(r, dtype=float)
        if r.shape != s.shape:
            raise ValueError(f"r must have the length of s ({len(s)}), got shape {r.shape}")
    goal = _check_goal(goal, n_states)
    if goal_in_model == "absorbing" and goal is None:
        raise ValueError('goal_in_model="absorbing" needs the goal state (goal=...)')
    S, A = n_states, n_actions
    pair = s * A + a
    counts = np.bincount(pair * S + s_next, minlength=S * A * S).reshape(S, A, S).astype(float)
    n_pair = counts.sum(axis=2)
    visited = n_pair > 0
    T_hat = counts / np.where(visited, n_pair, 1.0)[:, :, None]
    empty_s, empty_a = np.nonzero(~visited)
    T_hat[empty_s, empty_a, empty_s] = 1.0
    if r is None:
        R_hat = np.zeros((S, A))
    else:
        reward_sum = np.bincount(pair, weights=r, minlength=S * A).reshape(S, A)
        R_hat = np.where(visited, reward_sum / np.where(visited, n_pair, 1.0), 0.0)
    if goal_in_model == "absorbing":
        T_hat[goal] = 0.0
        T_hat[goal, :, goal] = 1.0
        R_hat[goal] = 0.0
    return T_hat, R_hat


def optimal_policy(
    T_hat: np.ndarray, R_hat: np.ndarray, goal: int | None, gamma: float = 0.9, *, tol: float = 1e-10
) -> np.ndarray:
    """OptimalPolicy (thesis 000, Algs 9-13 step 3): value iteration on the estimated model.

    The goal is treated as terminal: its rows become an absorbing, zero-reward self-loop (as in a
    :class:`~thesis_lib.rl.tabular.FiniteMDP` with ``terminal`` set), so the values are those
    of the episodic task whatever ``goal_in_model`` the graph uses. Value iteration (Algorithm 1 of
    thesis 002, eq. 2.7 of thesis 000) stops when the values are within ``tol`` of ``V*`` in the max
    norm; the policy is greedy, ``pi*(s) = argmax_a [R(s, a) + gamma sum_s' T(s'|s, a) V*(s')]``
    (eq. 2.6 with the omitted ``R`` and ``gamma`` restored, spec A27).

    Parameters
    ----------
    T_hat, R_hat
        The model from :func:`estimate_model`.
    goal
        The goal state (terminal); ``None`` for a task without a terminal state.
    gamma
        Discount of value iteration (0.9 in the thesis, sec. 6.1).
    tol
        Value-iteration accuracy [R: 1e-10, spec sec. 2.1].

    Returns
    -------
    numpy.ndarray
        ``(S,)`` integer actions. Ties (values within ``TIE_RTOL`` relative) go to the lowest action
        index [R] (spec sec. 2.2), so rounding noise cannot decide them.
    """
    T = np.array(T_hat, dtype=float)
    R = np.array(R_hat, dtype=float)
    if T.ndim != 3 or T.shape[0] != T.shape[2] or R.shape != T.shape[:2]:
        raise ValueError(f"need T_hat of shape (S, A, S) and R_hat of shape (S, A), got {T.shape}, {R.shape}")
    goal = _check_goal(goal, T.shape[0])
    terminal = np.zeros(T.shape[0], dtype=bool)
    if goal is not None:
        T[goal] = 0.0
        T[goal, :, goal] = 1.0
        R[goal] = 0.0
        terminal[goal] = True
    mdp = FiniteMDP(P=T, R=R, gamma=gamma, terminal=terminal)
    result = value_iteration(mdp, tol=tol)
    if not result.converged:
        warnings.warn("value iteration on the estimated model did not converge", RuntimeWarning, stacklevel=2)
    Q = action_values(mdp, result.values)
    best = Q.max(axis=1, keepdims=True)
    tied = Q >= best - TIE_RTOL * max(1.0, float(np.abs(Q).max()))
    return np.argmax(tied, axis=1)


def epsilon_greedy(
    policy: np.ndarray | None, epsilon: float, n_actions: int, *, n_states: int | None = None
) -> np.ndarray:
    """EpsPolicy (thesis 000, Algs 9-13 step 4): ``pi_eps(a|s) = eps/|A| + (1 - eps) 1[a = pi(s)]``.

    "With probability eps we explore, i.e. we use a random policy, and with probability 1 - eps we use
    the optimal policy" (Alg. 9 step 4). ``epsilon = 1`` is the uniform random walk, the domain PVFs;
    ``epsilon = 0`` "should be avoided" and is refused.

    Parameters
    ----------
    policy
        ``(S,)`` deterministic actions, or ``None`` when ``epsilon = 1`` (then give ``n_states``).
    epsilon
        Exploration factor in (0, 1].
    n_actions
        ``|A|``.
    n_states
        ``|S|``, needed only when ``policy`` is ``None``.

    Returns
    -------
    numpy.ndarray
        ``(S, A)`` row-stochastic matrix of action probabilities.
    """
    if not (isinstance(epsilon, numbers.Real) and 0.0 < epsilon <= 1.0):
        raise ValueError(f"epsilon must lie in (0, 1], got {epsilon!r}")
    if not is_int(n_actions) or n_actions < 1:
        raise ValueError(f"n_actions must be an integer >= 1, got {n_actions!r}")
    if policy is None:
        if epsilon != 1.0:
            raise ValueError(
                f"epsilon = {epsilon} < 1 needs the greedy policy; policy=None means the uniform walk"
            )
        if not is_int(n_states) or n_states < 1:
            raise ValueError(f"policy=None needs n_states (an integer >= 1), got {n_states!r}")
        return np.full((n_states, n_actions), 1.0 / n_actions)
    policy = np.asarray(policy)
    if policy.ndim != 1 or (n_states is not None and len(policy) != n_states):
        raise ValueError(f"policy must be a 1-D array of actions (one per state), got shape {policy.shape}")
    policy = _index_array(policy, n_actions, "policy")
    pi = np.full((len(policy), n_actions), epsilon / n_actions)
    pi[np.arange(len(policy)), policy] += 1.0 - epsilon
    return pi


def _policy_matrix(pi, n_states: int, n_actions: int) -> np.ndarray:
    pi = np.asarray(pi)
    if pi.shape == (n_states,):
        return np.eye(n_actions)[_index_array(pi, n_actions, "pi")]
    if pi.shape != (n_states, n_actions):
        raise ValueError(f"pi must have shape ({n_states},) or ({n_states}, {n_actions}), got {pi.shape}")
    pi = pi.astype(float)
    if np.any(pi < 0) or not np.allclose(pi.sum(axis=1), 1.0, atol=1e-10):
        raise ValueError("every row of pi must be a probability distribution")
    return pi


def _model(T) -> np.ndarray:
    T = np.asarray(T, dtype=float)
    if T.ndim != 3 or T.shape[0] != T.shape[2]:
        raise ValueError(f"T must have shape (S, A, S), got {T.shape}")
    return T


def state_chain(T: np.ndarray, pi: np.ndarray) -> np.ndarray:
    """StateChain: ``P(s_i, s_j) = sum_k T(s_j|s_i, a_k) pi(a_k|s_i)`` (thesis 000 sec. 5.2.2; Alg. 10 step
    5).

    Under the uniform policy this is the random walk of the domain; under any other it is the
    "biased walk" of sec. 5.3.1.

    Parameters
    ----------
    T
        ``(S, A, S)`` transition model.
    pi
        ``(S, A)`` action probabilities (e.g. from :func:`epsilon_greedy`) or ``(S,)`` actions.

    Returns
    -------
    numpy.ndarray
        ``(S, S)`` row-stochastic matrix.
    """
    T = _model(T)
    return np.einsum("sa,sat->st", _policy_matrix(pi, T.shape[0], T.shape[1]), T)


def state_action_chain(T: np.ndarray, pi: np.ndarray) -> np.ndarray:
    """SAChain: ``G((s_i, a_k), (s_j, a_l)) = T(s_j|s_i, a_k) pi(a_l|s_j)`` (thesis 000 sec. 5.3.3; Alg. 13
    step 5).

    The topology of the off-policy state-action graph of Osentoski and Mahadevan (sec. 3.2.6; every
    ``a'``), weighted on-policy. With the uniform policy it is ``T/|A|``, the domain state-action graph
    of sec. 6.1.1.

    Parameters
    ----------
    T
        ``(S, A, S)`` transition model.
    pi
        ``(S, A)`` action probabilities or ``(S,)`` actions.

    Returns
    -------
    numpy.ndarray
        ``(S*A, S*A)`` row-stochastic matrix; node ``(s, a)`` has index ``s * A + a``.
    """
    T = _model(T)
    S, A, _ = T.shape
    pi = _policy_matrix(pi, S, A)
    return (T.reshape(S * A, S)[:, :, None] * pi[None, :, :]).reshape(S * A, S * A)


def count_walk(
    s,
    s_next,
    n_states: int,
    *,
    goal: int | None = None,
    goal_in_model: str = "ordinary",
    sparse: bool = False,
):
    """The empirical random-walk matrix of Alg. 7 steps 2-4 (thesis 000 sec. 5.2.2).

    ``G_temp(i, j)`` counts the samples ``<s_i, a, r, s_j>`` pooled over the actions, and
    ``P_hat(i, j) = G_temp(i, j) / rs(i)`` with ``rs`` the row sums.

    Parameters
    ----------
    s, s_next
        Integer arrays of one length.
    n_states
        ``|S|``.
    goal, goal_in_model
        As in :func:`estimate_model`: ``"absorbing"`` replaces the goal's row by a self-loop.
    sparse
        Return a ``scipy.sparse`` CSR matrix (for large state spaces) instead of a dense array.

    Returns
    -------
    numpy.ndarray or scipy.sparse.csr_matrix
        ``(S, S)`` row-stochastic; a state with no sample gets a self-loop [R] (spec A11).
    """
    check_value("goal_in_model", goal_in_model, {"choices": GOAL_IN_MODEL})
    if not is_int(n_states) or n_states < 1:
        raise ValueError(f"n_states must be an integer >= 1, got {n_states!r}")
    s = _index_array(s, n_states, "s")
    s_next = _index_array(s_next, n_states, "s_next")
    if len(s) != len(s_next):
        raise ValueError(f"s and s_next must have one length, got {len(s)} and {len(s_next)}")
    goal = _check_goal(goal, n_states)
    if goal_in_model == "absorbing":
        if goal is None:
            raise ValueError('goal_in_model="absorbing" needs the goal state (goal=...)')
        keep = s != goal
        s, s_next = s[keep], s_next[keep]
    row_count = np.bincount(s, minlength=n_states).astype(float)
    empty = np.flatnonzero(row_count == 0)
    # self-loops for the empty rows (and the absorbing goal, whose samples were removed above)
    rows = np.concatenate([s, empty])
    cols = np.concatenate([s_next, empty])
    weights = np.concatenate([1.0 / row_count[s], np.ones(len(empty))])
    P = sp.coo_matrix((weights, (rows, cols)), shape=(n_states, n_states)).tocsr()
    P.sum_duplicates()
    return P if sparse else P.toarray()


def distance_graph(cells, *, delta: float = 1.0, metric: str = "euclidean") -> np.ndarray:
    """BuildGraphByDistance, Alg. 6 (thesis 000 sec. 5.2.1): ``G(i, j) = exp(-(D(s_i, s_j) / delta)^2)``.

    A fully connected, symmetric graph; the thesis lists no symmetrisation step for it. In sec. 6.1.1
    ``D`` is the Euclidean distance between cell coordinates, which ignores walls; ``delta`` is not
    given [R: 1, spec A13].

    Parameters
    ----------
    cells
        ``(S, d)`` coordinates of the states (``(row, col)`` in the grid world).
    delta
        Length scale, > 0.
    metric
        ``"euclidean"`` [R] or ``"manhattan"``.

    Returns
    -------
    numpy.ndarray
        ``(S, S)`` symmetric weights in (0, 1], with 1 on the diagonal.
    """
    check_value("metric", metric, {"choices": METRICS})
    if not (isinstance(delta, numbers.Real) and np.isfinite(delta) and delta > 0):
        raise ValueError(f"delta must be a finite number > 0, got {delta!r}")
    cells = np.asarray(cells, dtype=float)
    if cells.ndim == 1:
        cells = cells[:, None]
    if cells.ndim != 2:
        raise ValueError(f"cells must have shape (S, d), got {cells.shape}")
    D = cdist(cells, cells, metric="euclidean" if metric == "euclidean" else "cityblock")
    return np.exp(-((D / delta) ** 2))


# --- multi-step graphs ------------------------------------------------------------------------------


def _matrix_power(M, n: int):
    """``M^n`` (n >= 1) by repeated squaring, for dense or sparse ``M``."""
    if isinstance(M, np.ndarray):
        return np.linalg.matrix_power(M, n)
    result = None
    base = M
    while True:
        if n & 1:
            result = base if result is None else result @ base
        n >>= 1
        if not n:
            return result
        base = base @ base


def _power_sum(M, N: int):
    """``S_N = sum_{i=1}^N M^i`` with O(log N) products, for dense or sparse ``M``.

    Binary doubling over the bits of ``N`` after the leading one, keeping ``S_m`` and ``P_m = M^m``:
    ``S_{2m} = S_m + P_m S_m``; on a 1 bit ``P_{2m+1} = P_{2m} M`` and ``S_{2m+1} = S_{2m} + P_{2m+1}``
    (at the last bit, where ``P`` is no longer needed, ``S_{2m+1} = M + M S_{2m}``). That is
    ``2 floor(log2 N) + popcount(N) - 2`` products for ``N >= 2``: 16 for ``N = 150``, against 149 for
    the plain sum.
    """
    bits = bin(N)[3:]  # the bits after the leading 1; m = 1: S = P = M
    S = M
    P = M
    for position, bit in enumerate(bits):
        S = S + P @ S  # S_{2m}
        if position == len(bits) - 1:
            if bit == "1":
                S = M + M @ S
        else:
            P = P @ P  # M^{2m}
            if bit == "1":
                P = P @ M
                S = S + P
    return S


def multi_step(G, kind: str, *, t: int = 10, horizon: int = 150, gamma: float = 0.9):
    """Multi-step versions of a one-step chain ``G`` (thesis 000 sec. 5.2.2 and 5.3.2).

    - ``"one_step"``: ``G`` itself (Alg. 7; the one-step chains of Algs 10 and 13 step 5).
    - ``"t_step"``: ``G^t`` (Alg. 8 step 4, Alg. 10 step 6; the "normal" graphs of sec. 6.1), by
      repeated squaring. ``t`` is not given in the thesis [R: 10, spec A6].
    - ``"averaged"``: ``(1/N) sum_{i=1}^N G^i`` (Alg. 11, the "time-averaged transition probability
      matrix"), by binary doubling in O(log N) products.
    - ``"discounted"``: ``sum_{i=1}^N (1 - gamma) gamma^{i-1} G^i / (1 - gamma^N)`` (Algs 12 and 13
      step 6). Dense ``G``: the closed form ``(1-gamma)/(1-gamma^N) G (I - (gamma G)^N)(I - gamma G)^{-1}``
      (spec sec. 2.8), as one linear solve (``G`` and ``(I - gamma G)^{-1}`` commute) after a repeated
      squaring; sparse ``G``: the binary-doubling sum.

    ``N`` is ``horizon``, separate from the episode length that the thesis also calls N [R: 150
    everywhere, spec A8]; ``gamma`` is gamma_G, not stated [R: 0.9, spec A18].

    Parameters
    ----------
    G
        Square row-stochastic matrix, dense or ``scipy.sparse``.
    kind
        One of ``"one_step"``, ``"t_step"``, ``"averaged"``, ``"discounted"``.
    t
        Exponent of ``"t_step"``, an integer >= 1.
    horizon
        ``N`` of ``"averaged"`` and ``"discounted"``, an integer >= 1.
    gamma
        gamma_G of ``"discounted"``, in [0, 1).

    Returns
    -------
    numpy.ndarray or scipy.sparse.csr_matrix
        Same kind of matrix as ``G`` (a copy for ``"one_step"``); row-stochastic when ``G`` is (each
        form is a convex combination of powers of ``G``), and non-negative when ``G`` is (the dense
        closed form clips its rounding negatives, of order 1e-16, to 0, so that the Laplacians, which
        refuse negative weights, accept the graph).
    """
    check_value("kind", kind, {"choices": STEP_KINDS})
    if not is_int(t) or t < 1:
        raise ValueError(f"t must be an integer >= 1, got {t!r}")
    if not is_int(horizon) or horizon < 1:
        raise ValueError(f"horizon must be an integer >= 1, got {horizon!r}")
    if not (isinstance(gamma, numbers.Real) and 0.0 <= gamma < 1.0):
        raise ValueError(f"gamma must lie in [0, 1), got {gamma!r}")
    G = _square(G)
    dense = isinstance(G, np.ndarray)
    if kind == "one_step":
        return G.copy()
    if kind == "t_step":
        return _matrix_power(G, int(t))
    N = int(horizon)
    if kind == "averaged":
        return _power_sum(G, N) / N
    # discounted
    scale = (1.0 - gamma) / (1.0 - gamma**N)
    if dense:
        n = len(G)
        head = G - G @ np.linalg.matrix_power(gamma * G, N)  # G (I - (gamma G)^N)
        A = -gamma * G
        A[np.diag_indices(n)] += 1.0  # I - gamma G
        out = scipy.linalg.solve(A, head, overwrite_a=True, overwrite_b=True, check_finite=False)
        out *= scale
        return np.maximum(out, 0.0, out=out)  # the solve leaves rounding negatives (~1e-16) where G^i is 0
    if gamma == 0.0:
        return G.copy()
    return (scale / gamma) * _power_sum(gamma * G, N)


def symmetrize(G, mode: str = "prod"):
    """The symmetrisation step of Algs 7-13 (thesis 000 ch. 5): "G <- GG', where G' is the transpose of G".

    Parameters
    ----------
    G
        Square matrix, dense or ``scipy.sparse``.
    mode
        ``"prod"`` (default [R], the literal Matlab reading ``G G^T``, spec A7), ``"sum"``
        (``(G + G^T)/2``, the other reading and the undirected symmetrisation of sec. 3.2.5) or
        ``"none"`` (``G`` unchanged: the "Chung-proper" variant, for the directed Laplacians).

    Returns
    -------
    numpy.ndarray or scipy.sparse.csr_matrix
        Exactly symmetric for ``"prod"`` and ``"sum"``.
    """
    check_value("mode", mode, {"choices": SYMMETRIZE_MODES})
    G = _square(G)
    if mode == "none":
        return G.copy()
    W = G @ G.T if mode == "prod" else G + G.T
    W = (W + W.T) * 0.5 if mode == "prod" else W * 0.5  # exact symmetry (G G^T may differ by rounding)
    return W.tocsr() if sp.issparse(W) else W


# --- the whole construction -------------------------------------------------------------------------


@dataclass(frozen=True)
class GraphConfig:
    """Which graph of thesis 000 ch. 5 to build (spec sec. 2.8, 2.9).

    The defaults are Alg. 13, the discounted state-action graph of the main experiments (secs. 6.2,
    6.3), with ``epsilon = 1`` (domain PVFs). Fields that the chosen ``graph`` and ``steps`` do not
    use are ignored: ``t`` only matters for ``steps="t_step"``; ``horizon`` and ``gamma_graph`` for
    ``"averaged"``/``"discounted"``; ``delta``/``metric`` for the distance graph; ``symmetrize`` and
    ``goal_in_model`` for the ``"random_walk"`` and ``"model"`` graphs (Alg. 6 has no symmetrisation
    step; its kernel is symmetric). Bad values raise ``ValueError`` naming the field and what it
    allows; each field's provenance is listed below.
    """

    nodes: str = setting(
        "state_action",
        "THESIS §5.3.3 (Alg. 13)",
        '"state" (|S| nodes) or "state_action" (|S||A| nodes, the graph of secs. 6.2-6.3)',
        choices=NODES,
    )
    graph: str = setting(
        "model",
        "THESIS §5.3 (Algs 10-13)",
        '"distance" (Alg. 6; state nodes), "random_walk" (the count matrix of Algs 7-8; state nodes, '
        'epsilon = 1) or "model" (the chain of the estimated model under pi_eps: Algs 10-13)',
        choices=GRAPHS,
    )
    steps: str = setting(
        "discounted",
        "THESIS §5.3.2-5.3.3 (Algs 12-13)",
        '"one_step", "t_step", "averaged" or "discounted" (multi_step); the distance graph needs "one_step"',
        choices=STEP_KINDS,
    )
    t: int = setting(
        10, "REC A6", 'exponent of the t-step graph (the thesis: "an high value for t")', integer=True, low=1
    )
    horizon: int = setting(
        150,
        "AMBIG A8",
        "N of the averaged and discounted sums, separate from the episode length "
        "(150 everywhere; the literal N = 15 / 1 of sec. 6.3 is an ablation)",
        integer=True,
        low=1,
    )
    gamma_graph: float = setting(
        0.9, "REC A18", "gamma_G of the discounted graph, in [0, 1)", low=0.0, high=1.0, high_open=True
    )
    epsilon: float = setting(
        1.0,
        "THESIS §5.3.1 (Algs 9-13 step 4)",
        "exploration factor in (0, 1]: 1 gives domain PVFs, < 1 policy PVFs",
        low=0.0,
        low_open=True,
        high=1.0,
    )
    symmetrize: str = setting(
        "prod",
        "AMBIG A7",
        '"prod": W = G G\' (the literal last step of Algs 7-13), "sum": (G + G\')/2, '
        'or "none" (the Chung-proper variant, directed operators only)',
        choices=SYMMETRIZE_MODES,
    )
    goal_in_model: str = setting(
        "ordinary",
        "REC A11",
        '"ordinary": the goal is estimated like any other state; "absorbing": a '
        "zero-reward self-loop (estimate_model)",
        choices=GOAL_IN_MODEL,
    )
    delta: float = setting(1.0, "REC A13", "length scale of the distance graph (> 0)", low=0.0, low_open=True)
    metric: str = setting(
        "euclidean",
        "THESIS §6.1.1 / REC A13",
        'metric of the distance graph on the (row, col) coordinates ("Euclidean distance", THESIS)',
        choices=METRICS,
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.graph in ("distance", "random_walk"):
            if self.nodes != "state":
                raise ValueError(
                    f"nodes must be 'state' for graph={self.graph!r} (a graph on states); got {self.nodes!r}"
                )
            if self.epsilon != 1.0:
                raise ValueError(
                    f"epsilon must be 1.0 for graph={self.graph!r}, which has no policy; "
                    f"got {self.epsilon!r} (policy graphs: graph='model')"
                )
        if self.graph == "distance" and self.steps != "one_step":
            raise ValueError(
                "steps must be 'one_step' for graph='distance' (a kernel, not a Markov chain); "
                f"got {self.steps!r}"
            )


GraphConfig.__doc__ = parameters_docstring(GraphConfig)


def build_graph(
    config: GraphConfig,
    *,
    n_states: int,
    n_actions: int,
    s=None,
    a=None,
    s_next=None,
    r=None,
    goal: int | None = None,
    cells=None,
    gamma: float = 0.9,
):
    """Build the weight matrix ``W`` of ``config`` (thesis 000 ch. 5; the pipeline of spec sec. 2.9).

    ``"distance"``: Alg. 6 on ``cells``. ``"random_walk"``: Alg. 7 (``steps="t_step"``: Alg. 8), then
    the multi-step form and the symmetrisation. ``"model"``: EstimateModel -> value iteration (skipped
    when ``epsilon = 1``) -> ``pi_eps`` -> StateChain or SAChain -> :func:`multi_step` ->
    :func:`symmetrize` (Algs 10-13).

    Parameters
    ----------
    config
        The :class:`GraphConfig`.
    n_states, n_actions
        ``|S|`` and ``|A|``.
    s, a, s_next, r
        The samples (integer arrays and a float array of one length). ``"distance"`` needs none,
        ``"random_walk"`` needs ``s`` and ``s_next``, ``"model"`` needs ``s``, ``a``, ``s_next`` and,
        when ``epsilon < 1``, ``r``.
    goal
        The goal state: needed for value iteration (``epsilon < 1``; the goal is terminal there) and for
        ``goal_in_model="absorbing"``.
    cells
        ``(S, d)`` state coordinates, for ``"distance"``.
    gamma
        Discount of value iteration (0.9, sec. 6.1).

    Returns
    -------
    numpy.ndarray
        The ``(n, n)`` weight matrix, ``n = |S|`` or ``|S||A|``; symmetric unless
        ``symmetrize="none"``.
    """
    if not isinstance(config, GraphConfig):
        raise TypeError(f"config must be a GraphConfig, got {type(config).__name__}")
    if config.graph == "distance":
        if cells is None:
            raise ValueError("graph='distance' needs the state coordinates (cells=...)")
        cells = np.asarray(cells, dtype=float)
        if len(cells) != n_states:
            raise ValueError(f"cells must have one row per state ({n_states}), got {len(cells)}")
        return distance_graph(cells, delta=config.delta, metric=config.metric)
    if config.graph == "random_walk":
        if s is None or s_next is None:
            raise ValueError("graph='random_walk' needs the samples s and s_next")
        G = count_walk(s, s_next, n_states, goal=goal, goal_in_model=config.goal_in_model)
    else:
        if s is None or a is None or s_next is None:
            raise ValueError("graph='model' needs the samples s, a and s_next")
        if config.epsilon < 1.0 and (r is None or goal is None):
            raise ValueError(
                f"epsilon = {config.epsilon} < 1 needs the rewards r and the goal for value iteration"
            )
        T_hat, R_hat = estimate_model(
            s, a, s_next, r, n_states, n_actions, goal=goal, goal_in_model=config.goal_in_model
        )
        policy = None if config.epsilon == 1.0 else optimal_policy(T_hat, R_hat, goal, gamma)
        pi = epsilon_greedy(policy, config.epsilon, n_actions, n_states=n_states)
        G = state_chain(T_hat, pi) if config.nodes == "state" else state_action_chain(T_hat, pi)
    G = multi_step(G, config.steps, t=config.t, horizon=config.horizon, gamma=config.gamma_graph)
    return symmetrize(G, config.symmetrize)
