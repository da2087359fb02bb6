"""Batch reinforcement learning: fitted value iteration and fitted Q iteration (thesis 002, ch. 3).

The learner receives a fixed batch of transitions ``(s, a, r, s')`` and never interacts with the
environment (sec. 3 intro). Implemented here:

- :func:`fitted_value_iteration`, Algorithm 7 / eq. 3.1, ``V_{t+1} = Pi_X(T* V_t)``, on a finite MDP whose
  Bellman operator is computed exactly at the support states ``X``, with a max-norm nonexpansion
  (:class:`KNNAverager`, Theorem 3 / Gordon 1995) or a least-squares linear fit (:class:`LeastSquaresLinear`,
  which can diverge: :func:`tsitsiklis_van_roy_example`);
- :func:`fitted_q_iteration`, Algorithm 8 with any regressor (Ernst, Geurts and Wehenkel, JMLR 6, 2005), with
  per-iteration logs: the sup-norm change of the iterates (the convergence of Def. 16) and the boundedness
  of eq. 3.5.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from thesis_lib.core.progress import progress
from thesis_lib.highway import trees
from thesis_lib.rl.tabular import FiniteMDP, bellman_optimality

#: Relative slack of the eq. 3.5 checks: a bound ``b`` holds when it is exceeded by at most
#: ``1e-9 * max(1, B_r / (1 - gamma))``.
BOUND_TOLERANCE = 1e-9


# --- batches ----------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Transitions:
    """A batch ``X = {(s_n, a_n, r_n, s_{n+1})}`` of ``N`` transitions (thesis 002, ch. 3 intro).

    The arrays are copied and made read-only.

    Parameters
    ----------
    states, next_states : array-like of shape (N, d)
        State features before and after each transition.
    actions : array-like of int, shape (N,)
        Actions, non-negative integers.
    rewards : array-like of shape (N,)
        Rewards, finite.
    terminal : array-like of bool, shape (N,)
        Whether ``s_{n+1}`` is terminal: FQI does not bootstrap from it. A time-limit truncation is not
        terminal.
    """

    states: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_states: np.ndarray
    terminal: np.ndarray

    def __post_init__(self) -> None:
        states = np.array(self.states, dtype=float)
        next_states = np.array(self.next_states, dtype=float)
        actions, terminal = np.array(self.actions), np.array(self.terminal)
        rewards = np.array(self.rewards, dtype=float)
        if states.ndim != 2 or len(states) == 0:
            raise ValueError(f"states must have shape (N, d) with N >= 1, got {states.shape}")
        if next_states.shape != states.shape:
            raise ValueError(
                f"next_states must have the shape of states {states.shape}, got {next_states.shape}"
            )
        n = len(states)
        for name, value in (("actions", actions), ("rewards", rewards), ("terminal", terminal)):
            if value.shape != (n,):
                raise ValueError(f"{name} must have shape ({n},), got {value.shape}")
        if not np.issubdtype(actions.dtype, np.integer) or actions.min() < 0:
            raise ValueError(f"actions must be non-negative integers, got dtype {actions.dtype}")
        if terminal.dtype != bool:
            raise ValueError(f"terminal must be boolean, got dtype {terminal.dtype}")
        if not (np.isfinite(states).all() and np.isfinite(next_states).all() and np.isfinite(rewards).all()):
            raise ValueError("states, next_states and rewards must be finite")
        arrays = {
            "states": states,
            "actions": actions.astype(np.int64),
            "rewards": rewards,
            "next_states": next_states,
            "terminal": terminal,
        }
        for name, value in arrays.items():
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self.rewards)

    def subset(self, n: int) -> Transitions:
        """The first ``n`` transitions, ``1 <= n <= len(self)``."""
        if not 1 <= n <= len(self):
            raise ValueError(f"n must lie in [1, {len(self)}], got {n}")
        return Transitions(
            self.states[:n], self.actions[:n], self.rewards[:n], self.next_states[:n], self.terminal[:n]
        )

    @classmethod
    def concatenate(cls, batches: Sequence[Transitions]) -> Transitions:
        """The transitions of ``batches``, one batch after the other."""
        if not batches:
            raise ValueError("need at least one batch to concatenate")
        return cls(
            *(
                np.concatenate([getattr(b, name) for b in batches])
                for name in ("states", "actions", "rewards", "next_states", "terminal")
            )
        )


# --- fitted Q iteration -----------------------------------------------------------------------------


def _state_action_rows(states: np.ndarray, n_actions: int) -> np.ndarray:
    """Regressor inputs ``[s, a]`` for every state and every action, state-major: row ``i * n_actions
    + a``."""
    states = np.asarray(states, dtype=float)
    return np.column_stack([np.repeat(states, n_actions, axis=0), np.tile(np.arange(n_actions), len(states))])


def _predict(regressor, rows: np.ndarray) -> np.ndarray:
    return trees.predict(regressor, rows).reshape(len(rows))


@dataclass(frozen=True, eq=False)
class QFunction:
    """An action-value function ``Q(s, a)`` given by a regressor on inputs ``[s, a]`` (Ernst's ``(x, u)``).

    Parameters
    ----------
    regressor
        A fitted regressor with ``predict``, whose inputs are the state features followed by the action
        as one integer feature.
    n_actions : int
        Number of actions.
    """

    regressor: Any
    n_actions: int

    def values(self, states) -> np.ndarray:
        """``Q(s, a)`` for every state (rows of ``states``, shape ``(n, d)``) and action: shape ``(n,
        n_actions)``."""
        states = np.asarray(states, dtype=float)
        return _predict(self.regressor, _state_action_rows(states, self.n_actions)).reshape(len(states), -1)

    def greedy(self, states) -> np.ndarray:
        """The greedy policy ``argmax_a Q(s, a)`` (Algorithm 8, line 6), ties broken toward the
        lowest action."""
        return np.argmax(self.values(states), axis=1)


@dataclass(frozen=True)
class FQIIteration:
    """What one FQI iteration ``n`` records (thesis 002, Algorithm 8; eq. 3.5; Def. 16).

    All statistics of ``Q_n`` are taken on the *evaluation rows*: the batch's pairs ``(s_k, a_k)`` and its
    next states with every action, ``(s'_k, a)`` for all ``a``.

    Attributes
    ----------
    n : int
        Iteration index, ``1..T`` (``Q_1 = Pi_X R``).
    sup_diff : float
        ``||Q_n - Q_{n-1}||_inf`` on the evaluation rows, with ``Q_0 = 0``. With a fixed kernel (eq. 3.2-3.3)
        it shrinks at least by ``gamma`` per iteration.
    q_min, q_max : float
        Extremes of ``Q_n`` on the evaluation rows.
    abs_bound : float
        ``B_r / (1 - gamma)``, ``B_r = max |r|`` (eq. 3.5).
    lower_bound, upper_bound : float
        ``r_min (1 - gamma^n) / (1 - gamma)`` and ``r_max (1 - gamma^n) / (1 - gamma)``, the sharper form of
        eq. 3.5. When the batch has terminal transitions, whose targets are ``r`` alone, they are widened to
        ``min(., r_min)`` and ``max(., r_max)``.
    within_abs_bound, within_sharp_bounds : bool
        Whether ``max(|q_min|, |q_max|) <= abs_bound`` and ``lower_bound <= q_min, q_max <= upper_bound``,
        up to :data:`BOUND_TOLERANCE`.
    fit_seconds : float
        Wall time of the regressor's ``fit``.
    evaluation : Any
        What the callback returned for ``Q_n`` (``None`` without a callback).
    """

    n: int
    sup_diff: float
    q_min: float
    q_max: float
    abs_bound: float
    lower_bound: float
    upper_bound: float
    within_abs_bound: bool
    within_sharp_bounds: bool
    fit_seconds: float
    evaluation: Any = None


@dataclass(frozen=True, eq=False)
class FQIResult:
    """Output of :func:`fitted_q_iteration`: one record per iteration and the final ``Q_T``."""

    iterations: list[FQIIteration]
    q_function: QFunction


def _eq_3_5_bounds(rewards: np.ndarray, gamma: float, n: int, any_terminal: bool) -> tuple[float, float]:
    horizon = (1 - gamma**n) / (1 - gamma)
    lower, upper = rewards.min() * horizon, rewards.max() * horizon
    if any_terminal:
        lower, upper = min(lower, rewards.min()), max(upper, rewards.max())
    return float(lower), float(upper)


def fitted_q_iteration(
    batch: Transitions,
    regressor_factory: Callable[[int], Any],
    *,
    n_actions: int,
    gamma: float,
    n_iterations: int,
    callback: Callable[[int, QFunction], Any] | None = None,
    progress_desc: str | None = None,
) -> FQIResult:
    """Fitted Q iteration (thesis 002, Algorithm 8; Ernst et al. 2005).

    ``Q_1 = Pi_X R`` regresses ``r_k`` on ``(s_k, a_k)``; for ``n >= 1`` the targets are
    ``q_k = r_k + gamma (1 - terminal_k) max_a Q_n(s'_k, a)`` (all actions predicted at once on the stacked
    ``N * n_actions`` rows) and ``Q_{n+1} = Pi_X q``. The regressor input is the state features followed by
    the action as one integer feature.

    Parameters
    ----------
    batch : Transitions
        The fixed batch.
    regressor_factory : callable
        ``regressor_factory(n)`` returns the regressor that fits ``Q_n``, ``n = 1..T``: a new one (e.g. with
        ``random_state = base_seed + n``), or the same instance at every call, which a
        :class:`~thesis_lib.highway.trees.FrozenTotallyRandomizedTrees` or
        :class:`~thesis_lib.highway.trees.KDTreeRegressor` uses to keep its structure.
    n_actions : int
        Number of actions; the batch's actions must lie in ``[0, n_actions)``.
    gamma : float
        Discount in ``[0, 1)``.
    n_iterations : int
        ``T >= 1``, the number of regressions.
    callback : callable, optional
        ``callback(n, q_function)`` after iteration ``n``, e.g. to evaluate the greedy policy; its return
        value
        is stored in the iteration's ``evaluation``. ``q_function`` wraps the live regressor, so use it within
        the callback (a reused regressor is refitted at the next iteration).
    progress_desc : str, optional
        Label of a progress bar over the iterations; none without it.

    Returns
    -------
    FQIResult
        The per-iteration records (see :class:`FQIIteration` for the rows the statistics are taken on) and
        ``Q_T``. Earlier regressors are not kept.
    """
    if n_actions < 1 or batch.actions.max() >= n_actions:
        raise ValueError(f"n_actions must be >= 1 and exceed every action of the batch, got {n_actions}")
    if not 0.0 <= gamma < 1.0:
        raise ValueError(f"gamma must lie in [0, 1), got {gamma}")
    if n_iterations < 1:
        raise ValueError(f"n_iterations must be >= 1, got {n_iterations}")
    N = len(batch)
    inputs = np.column_stack([batch.states, batch.actions])
    evaluation_rows = np.vstack([inputs, _state_action_rows(batch.next_states, n_actions)])
    bootstrap = gamma * ~batch.terminal
    abs_bound = float(np.abs(batch.rewards).max()) / (1 - gamma)
    tolerance = BOUND_TOLERANCE * max(1.0, abs_bound)
    any_terminal = bool(batch.terminal.any())
    previous = np.zeros(len(evaluation_rows))
    targets = batch.rewards
    iterations: list[FQIIteration] = []
    steps = range(1, n_iterations + 1)
    for n in steps if progress_desc is None else progress(steps, desc=progress_desc):
        regressor = regressor_factory(n)
        start = time.perf_counter()
        regressor.fit(inputs, targets)
        fit_seconds = time.perf_counter() - start
        current = _predict(regressor, evaluation_rows)
        q_min, q_max = float(current.min()), float(current.max())
        lower, upper = _eq_3_5_bounds(batch.rewards, gamma, n, any_terminal)
        q_function = QFunction(regressor, n_actions)
        iterations.append(
            FQIIteration(
                n=n,
                sup_diff=float(np.abs(current - previous).max()),
                q_min=q_min,
                q_max=q_max,
                abs_bound=abs_bound,
                lower_bound=lower,
                upper_bound=upper,
                within_abs_bound=max(-q_min, q_max) <= abs_bound + tolerance,
                within_sharp_bounds=lower - tolerance <= q_min and q_max <= upper + tolerance,
                fit_seconds=fit_seconds,
                evaluation=None if callback is None else callback(n, q_function),
            )
        )
        targets = batch.rewards + bootstrap * current[N:].reshape(N, n_actions).max(axis=1)
        previous = current
    return FQIResult(iterations, q_function)


# --- fitted value iteration -------------------------------------------------------------------------


class StateApproximator(Protocol):
    """The approximation operator ``Pi_X`` of sec. 3.1: values at the support states to values everywhere."""

    def project(self, support: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Fit ``targets`` (the values at the states ``support``) and return the fit at every state."""


def _state_features(features) -> np.ndarray:
    features = np.asarray(features, dtype=float)
    features = features[:, None] if features.ndim == 1 else features
    if features.ndim != 2:
        raise ValueError(f"features must have shape (S,) or (S, d), got {features.shape}")
    return features


class KNNAverager:
    """``Pi_X f(s)`` = mean of ``f`` at the ``k`` support states nearest to ``s`` (Euclidean, in
    ``features``).

    Its weights are non-negative and sum to one, so it is a nonexpansion in max norm and FVI with it
    converges at rate ``gamma`` (thesis 002, Theorem 3; Gordon 1995). Distance ties go to the support state
    listed first.

    Parameters
    ----------
    features : array-like of shape (S,) or (S, d)
        Features of every state.
    k : int
        Number of neighbours, ``1 <= k <= len(support)``.
    """

    def __init__(self, features, k: int):
        if k < 1:
            raise ValueError(f"k must be >= 1, got {k}")
        self.features = _state_features(features)
        self.k = k

    def project(self, support: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """The ``k``-nearest-support-state average of ``targets`` at every state."""
        if self.k > len(support):
            raise ValueError(f"k={self.k} exceeds the {len(support)} support states")
        gaps = self.features[:, None, :] - self.features[support][None, :, :]
        nearest = np.argsort(np.sum(gaps**2, axis=2), axis=1, kind="stable")[:, : self.k]
        return np.asarray(targets, dtype=float)[nearest].mean(axis=1)


class LeastSquaresLinear:
    """``Pi_X f = Phi w``, ``w`` the least-squares fit of ``f`` on the support states (thesis 002, sec. 3.1).

    Not a max-norm nonexpansion: FVI with it can diverge (Gordon 1995; :func:`tsitsiklis_van_roy_example`).
    The features are used as given (add a constant column for an intercept).

    Parameters
    ----------
    features : array-like of shape (S,) or (S, d)
        Features ``Phi`` of every state.
    """

    def __init__(self, features):
        self.features = _state_features(features)

    def project(self, support: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """The least-squares linear fit of ``targets`` at ``support``, evaluated at every state."""
        weights, *_ = np.linalg.lstsq(self.features[support], np.asarray(targets, dtype=float), rcond=None)
        return self.features @ weights


@dataclass(frozen=True, eq=False)
class FVIResult:
    """Output of :func:`fitted_value_iteration`.

    ``values_history[t]`` is ``V_t`` at every state (row 0 is ``V_0``); ``sup_diffs[t]`` is
    ``||V_{t+1} - V_t||_inf`` over all states.
    """

    values_history: np.ndarray
    sup_diffs: np.ndarray

    @property
    def values(self) -> np.ndarray:
        return self.values_history[-1]


def fitted_value_iteration(
    mdp: FiniteMDP,
    states,
    approximator: StateApproximator,
    *,
    n_iterations: int,
    V0: np.ndarray | None = None,
) -> FVIResult:
    """Fitted value iteration (thesis 002, Algorithm 7, eq. 3.1): ``V_{t+1} = Pi_X(T* V_t)``.

    ``T* V_t`` is computed exactly from the MDP, and only at the support states ``X``; the approximator
    extends the fit to every state.

    Parameters
    ----------
    mdp : FiniteMDP
    states : array-like of int
        The support states ``X``.
    approximator : StateApproximator
        ``Pi_X``, e.g. :class:`KNNAverager` or :class:`LeastSquaresLinear`.
    n_iterations : int
        ``T >= 1``.
    V0 : array-like of shape (S,), optional
        Initial values; default zero.

    Returns
    -------
    FVIResult
    """
    support = np.asarray(states, dtype=np.intp)
    if support.ndim != 1 or len(support) == 0 or support.min() < 0 or support.max() >= mdp.n_states:
        raise ValueError(f"states must be a non-empty 1-D array of states in [0, {mdp.n_states})")
    if n_iterations < 1:
        raise ValueError(f"n_iterations must be >= 1, got {n_iterations}")
    V = np.zeros(mdp.n_states) if V0 is None else np.asarray(V0, dtype=float)
    if V.shape != (mdp.n_states,):
        raise ValueError(f"V0 must have shape ({mdp.n_states},), got {V.shape}")
    history = [V]
    for _ in range(n_iterations):
        history.append(approximator.project(support, bellman_optimality(mdp, history[-1])[support]))
    history = np.array(history)
    return FVIResult(history, np.abs(np.diff(history, axis=0)).max(axis=1))


def tsitsiklis_van_roy_example(gamma: float) -> tuple[FiniteMDP, np.ndarray]:
    """The two-state counterexample of Tsitsiklis and Van Roy (1996) to least-squares FVI (claim C8).

    States 1 and 2 (indices 0 and 1) have the feature ``phi = 1, 2``; one action moves both to state 2 with
    reward 0, so ``V* = 0``. With ``V = w phi`` and both states as support, least-squares FVI gives
    ``w_{t+1} = (6 gamma / 5) w_t``: it diverges for ``gamma > 5/6``, whereas a max-norm nonexpansion
    converges (Theorem 3).

    Returns
    -------
    mdp : FiniteMDP
    features : ndarray of shape (2, 1)
    """
    P = np.zeros((2, 1, 2))
    P[:, 0, 1] = 1.0
    return FiniteMDP(P=P, R=np.zeros((2, 1)), gamma=gamma), np.array([[1.0], [2.0]])
