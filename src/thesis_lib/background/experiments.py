"""Experiments of the Background chapter (thesis 002 ch. 2; thesis 000 sec. 2.1; thesis 001 ch. 3).

- :func:`dp_convergence`: value iteration vs policy iteration on random finite MDPs, both checked
  against exact policy evaluation (Theorem 1, eq. 2.17, Algorithms 1 and 2);
- :func:`td_curves`: SARSA vs Q-learning on a slippery grid world under GLIE schedules
  (Algorithms 3 and 4, Def. 15), measured against the exact ``V*``;
- :func:`claims`: the chapter's ledger (claims C9 to C11 of the Part III spec, and the max-norm
  contraction of thesis 002 ch. 2 footnote 2).

The thesis gives no numbers for these checks; every size below is this book's choice and a config field.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from thesis_lib.core.config import parameters_docstring, setting, validate
from thesis_lib.core.profiles import budget
from thesis_lib.core.runner import run_jobs
from thesis_lib.core.seeding import make_rng, spawn_seeds
from thesis_lib.rl import tabular
from thesis_lib.rl.gridworld import BACKGROUND_LAYOUT, grid_world

NOTEBOOK = "notebooks/background/mdp_experiments.md"
BASE_SEED = 2026


# --- dynamic programming on random MDPs --------------------------------------------------------------


#: The provenance of the Background's sizes: the thesis gives no numbers for these checks.
BOOK = "REC the book's choice"


@dataclass(frozen=True)
class DPConfig:
    """A random MDP family and the tolerance of value iteration.

    Every size is this book's choice (REC); bad values raise ``ValueError`` naming the field.
    """

    n_states: int = setting(20, BOOK, "states of each random MDP", integer=True, low=1)
    n_actions: int = setting(4, BOOK, "actions of each random MDP", integer=True, low=1)
    gamma: float = setting(0.9, BOOK, "discount factor, in [0, 1)", low=0.0, high=1.0, high_open=True)
    branching: int = setting(
        3,
        BOOK,
        "successor states of each (s, a), drawn with Dirichlet weights; at most n_states",
        integer=True,
        low=1,
    )
    vi_tol: float = setting(
        1e-12, BOOK, "value iteration stops within this max-norm distance of V*", low=0.0, low_open=True
    )
    contraction_pairs: int = setting(
        200, BOOK, "random value-function pairs (U, W) of the contraction check of T*", integer=True, low=1
    )

    def __post_init__(self) -> None:
        validate(self)
        if self.branching > self.n_states:
            raise ValueError(f"branching={self.branching!r} must be at most n_states={self.n_states!r}")


DPConfig.__doc__ = parameters_docstring(DPConfig)


@dataclass(frozen=True)
class DPRun:
    vi_error: np.ndarray  # ||V_k - V*||_inf after k VI sweeps
    pi_error: np.ndarray  # ||V^{pi_k} - V*||_inf after k PI improvements
    vi_pi_gap: float  # ||V_VI - V_PI||_inf
    vi_policy_gap: float  # ||V^{greedy(V_VI)} - V*||_inf: VI's policy is optimal, whatever its ties
    same_policy: bool
    evaluation_gap: float  # ||closed form (2.17) - iterated T^pi||_inf for a random policy
    contraction_ratio: float  # max ||T*U - T*W|| / ||U - W|| over random pairs


def dp_run(config: DPConfig, seed: int) -> DPRun:
    """One random MDP: VI and PI, exact evaluation, and a contraction check of ``T*``."""
    rng = make_rng(seed)
    mdp = tabular.random_mdp(
        config.n_states, config.n_actions, gamma=config.gamma, seed=rng, branching=config.branching
    )
    vi = tabular.value_iteration(mdp, tol=config.vi_tol)
    pi = tabular.policy_iteration(mdp)
    v_star = pi.values

    policy = rng.dirichlet(np.ones(mdp.n_actions), size=mdp.n_states)
    iterated = np.zeros(mdp.n_states)
    for _ in range(100_000):
        updated = tabular.bellman_expectation(mdp, policy, iterated)
        done = np.max(np.abs(updated - iterated)) < 1e-14
        iterated = updated
        if done:
            break
    closed = tabular.policy_evaluation(mdp, policy)

    ratios = []
    for _ in range(config.contraction_pairs):
        U, W = rng.standard_normal((2, mdp.n_states)) * 10
        gap = np.max(np.abs(tabular.bellman_optimality(mdp, U) - tabular.bellman_optimality(mdp, W)))
        ratios.append(gap / np.max(np.abs(U - W)))
    return DPRun(
        vi_error=np.max(np.abs(vi.values_history - v_star), axis=1),
        pi_error=np.max(np.abs(pi.values_history - v_star), axis=1),
        vi_pi_gap=float(np.max(np.abs(vi.values - pi.values))),
        vi_policy_gap=float(np.max(np.abs(tabular.policy_evaluation(mdp, vi.policy) - v_star))),
        same_policy=bool(np.array_equal(vi.policy, pi.policy)),
        evaluation_gap=float(np.max(np.abs(closed - iterated))),
        contraction_ratio=float(max(ratios)),
    )


@dataclass(frozen=True)
class DPConvergence:
    """:func:`dp_run` over several random MDPs; error curves padded with NaN past convergence."""

    config: DPConfig
    vi_error: np.ndarray  # (n_mdps, max VI sweeps + 1)
    pi_error: np.ndarray  # (n_mdps, max PI steps + 1)
    vi_pi_gap: np.ndarray
    vi_policy_gap: np.ndarray
    same_policy: np.ndarray
    evaluation_gap: np.ndarray
    contraction_ratio: np.ndarray


def _pad(curves: list[np.ndarray]) -> np.ndarray:
    out = np.full((len(curves), max(len(c) for c in curves)), np.nan)
    for row, curve in zip(out, curves):
        row[: len(curve)] = curve
    return out


def dp_convergence(profile: str | None = None, config: DPConfig = DPConfig()) -> DPConvergence:
    """VI and PI on ``budget("background")["random_mdps"]`` random MDPs."""
    n = budget("background", profile)["random_mdps"]
    runs = run_jobs(dp_run, [(config, s) for s in spawn_seeds(BASE_SEED, n)], desc="VI vs PI")
    return DPConvergence(
        config=config,
        vi_error=_pad([r.vi_error for r in runs]),
        pi_error=_pad([r.pi_error for r in runs]),
        vi_pi_gap=np.array([r.vi_pi_gap for r in runs]),
        vi_policy_gap=np.array([r.vi_policy_gap for r in runs]),
        same_policy=np.array([r.same_policy for r in runs]),
        evaluation_gap=np.array([r.evaluation_gap for r in runs]),
        contraction_ratio=np.array([r.contraction_ratio for r in runs]),
    )


# --- SARSA and Q-learning on a grid world ------------------------------------------------------------


ALGORITHMS = {"sarsa": tabular.sarsa, "q_learning": tabular.q_learning}
SCHEDULES = (1.0, 10.0)  # epsilon = 1/k (the thesis's) and the slower 10/k


@dataclass(frozen=True)
class TDConfig:
    """One model-free run on the grid world ``layout`` (see :mod:`thesis_lib.rl.gridworld`).

    ``epsilon_scale`` sets the GLIE schedule ``epsilon_k = min(1, scale / k)``; ``scale = 1`` is the
    ``epsilon = 1/t`` of Def. 15. Step sizes are ``n^-alpha_power`` per state-action pair. The sizes
    are this book's choice (REC); bad values raise ``ValueError`` naming the field.
    """

    algorithm: str = setting(
        "q_learning",
        BOOK,
        '"sarsa" (thesis 002 Algorithm 3) or "q_learning" (Algorithm 4)',
        choices=tuple(ALGORITHMS),
    )
    episodes: int = setting(3000, BOOK, "training episodes", integer=True, low=0)
    eval_every: int = setting(50, BOOK, "episodes between two snapshots of Q", integer=True, low=1)
    epsilon_scale: float = setting(
        1.0,
        "THESIS 002 Def. 15 / REC the book's choice",
        "c of the GLIE schedule epsilon_k = min(1, c / k) "
        "over episodes k; 1 is the epsilon = 1/t of Def. 15 (t read as the episode: the book's reading)",
        low=0.0,
        low_open=True,
    )
    alpha_power: float = setting(
        0.6,
        BOOK,
        "step size n^-alpha_power of the n-th update of a pair, in (0.5, 1] (Robbins-Monro)",
        low=0.5,
        low_open=True,
        high=1.0,
    )
    max_steps: int = setting(500, BOOK, "steps before an episode is cut", integer=True, low=1)
    layout: tuple[str, ...] = setting(
        BACKGROUND_LAYOUT,
        BOOK,
        "rows of the grid world ('.' free, '#' wall, 'G' goal)",
        sequence=True,
        min_length=1,
        text=True,
    )
    slip: float = setting(
        0.1, BOOK, "probability that the chosen move is replaced by a uniformly random one", low=0.0, high=1.0
    )
    gamma: float = setting(0.95, BOOK, "discount factor, in [0, 1)", low=0.0, high=1.0, high_open=True)

    def __post_init__(self) -> None:
        validate(self)


TDConfig.__doc__ = parameters_docstring(TDConfig)


@dataclass(frozen=True)
class TDRun:
    value_error: np.ndarray  # ||max_a Q_k - V*||_inf per snapshot
    policy_loss: np.ndarray  # mu^T (V* - V^{greedy(Q_k)}) per snapshot
    policy_optimal: np.ndarray  # greedy(Q_k) is optimal (to 1e-9) at every state, per snapshot
    final_policy: np.ndarray
    episodes: np.ndarray


def td_run(config: TDConfig, seed: int) -> TDRun:
    """SARSA or Q-learning on the grid world, each snapshot scored against the exact ``V*``."""
    if config.algorithm not in ALGORITHMS:
        raise ValueError(f"algorithm must be one of {sorted(ALGORITHMS)}, got {config.algorithm!r}")
    world = grid_world(config.layout, slip=config.slip, gamma=config.gamma)
    mdp = world.mdp
    v_star = tabular.policy_iteration(mdp).values
    result = ALGORITHMS[config.algorithm](
        mdp,
        episodes=config.episodes,
        seed=seed,
        epsilon=tabular.glie_epsilon(config.epsilon_scale),
        alpha_power=config.alpha_power,
        max_steps=config.max_steps,
        eval_every=config.eval_every,
    )
    losses = []
    for Q in result.snapshots:
        losses.append(v_star - tabular.policy_evaluation(mdp, tabular.greedy_policy(Q)))
    losses = np.array(losses)
    return TDRun(
        value_error=np.max(np.abs(result.snapshots.max(axis=2) - v_star), axis=1),
        policy_loss=losses @ mdp.mu,
        policy_optimal=np.all(losses <= 1e-9, axis=1),
        final_policy=tabular.greedy_policy(result.Q),
        episodes=result.snapshot_episodes,
    )


@dataclass(frozen=True)
class TDCurves:
    """Learning curves over seeds, keyed ``"<algorithm> eps=<scale>/k"``, and the exact solution."""

    episodes: np.ndarray
    value_error: dict[str, np.ndarray]  # (n_seeds, n_snapshots)
    policy_loss: dict[str, np.ndarray]
    policy_optimal: dict[str, np.ndarray]
    final_policy: dict[str, np.ndarray]  # seed 0's final greedy policy
    epsilon_scale: dict[str, float]  # each curve's GLIE scale c (1.0: the thesis's epsilon = 1/t)
    layout: tuple[str, ...]
    cells: np.ndarray
    v_star: np.ndarray
    q_star: np.ndarray
    optimal_policy: np.ndarray
    n_seeds: int


def td_label(algorithm: str, scale: float) -> str:
    name = {"sarsa": "SARSA", "q_learning": "Q-learning"}[algorithm]
    return f"{name}, ε = {scale:g}/k"


def td_curves(profile: str | None = None, base: TDConfig = TDConfig()) -> TDCurves:
    """Both algorithms under both GLIE schedules, ``budget("background")["td_seeds"]`` seeds each.

    ``base`` supplies the world (layout, slip, gamma) and the step sizes; the algorithms, the
    schedules (:data:`SCHEDULES`) and the budgets come from this function and the profile.
    """
    b = budget("background", profile)
    seeds = spawn_seeds(BASE_SEED + 1, b["td_seeds"])
    configs = {
        td_label(alg, scale): TDConfig(
            algorithm=alg,
            episodes=b["td_episodes"],
            eval_every=b["eval_every"],
            epsilon_scale=scale,
            alpha_power=base.alpha_power,
            max_steps=base.max_steps,
            layout=base.layout,
            slip=base.slip,
            gamma=base.gamma,
        )
        for alg in ALGORITHMS
        for scale in SCHEDULES
    }
    jobs = [(config, seed) for config in configs.values() for seed in seeds]
    runs = run_jobs(td_run, jobs, desc="SARSA and Q-learning")
    by_label = {label: runs[i * len(seeds) : (i + 1) * len(seeds)] for i, label in enumerate(configs)}
    world = grid_world(base.layout, slip=base.slip, gamma=base.gamma)
    exact = tabular.policy_iteration(world.mdp)
    return TDCurves(
        episodes=runs[0].episodes,
        value_error={k: np.array([r.value_error for r in v]) for k, v in by_label.items()},
        policy_loss={k: np.array([r.policy_loss for r in v]) for k, v in by_label.items()},
        policy_optimal={k: np.array([r.policy_optimal for r in v]) for k, v in by_label.items()},
        final_policy={k: v[0].final_policy for k, v in by_label.items()},
        epsilon_scale={k: config.epsilon_scale for k, config in configs.items()},
        layout=base.layout,
        cells=world.cells,
        v_star=exact.values,
        q_star=tabular.action_values(world.mdp, exact.values),
        optimal_policy=exact.policy,
        n_seeds=len(seeds),
    )


def greedy_policies(profile: str | None = None) -> TDCurves:
    """The data of :func:`td_curves` (cached), drawn as arrows on the grid."""
    return td_curves(profile)
