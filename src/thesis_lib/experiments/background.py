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

from thesis_lib import plotting
from thesis_lib.algorithms import tabular
from thesis_lib.claims import ClaimRecord, fraction_verdict, judge
from thesis_lib.envs.gridworld import BACKGROUND_LAYOUT, grid_world
from thesis_lib.profiles import budget, current_profile
from thesis_lib.registry import register_claims, register_figure
from thesis_lib.runner import run_jobs
from thesis_lib.seeding import make_rng, spawn_seeds

NOTEBOOK = "notebooks/background/mdp_experiments.md"
BASE_SEED = 2026


# --- dynamic programming on random MDPs --------------------------------------------------------------


@dataclass(frozen=True)
class DPConfig:
    """A random MDP family and the tolerance of value iteration."""

    n_states: int = 20
    n_actions: int = 4
    gamma: float = 0.9
    branching: int = 3
    vi_tol: float = 1e-12
    contraction_pairs: int = 200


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


@register_figure(
    "background/vi-vs-pi",
    title="Value error of value iteration and policy iteration on random MDPs",
    notebook=NOTEBOOK,
    plot=plotting.plot_dp_convergence,
)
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


@dataclass(frozen=True)
class TDConfig:
    """One model-free run on the grid world ``layout`` (see :mod:`thesis_lib.envs.gridworld`).

    ``epsilon_scale`` sets the GLIE schedule ``epsilon_k = min(1, scale / k)``; ``scale = 1`` is the
    ``epsilon = 1/t`` of Def. 15. Step sizes are ``n^-alpha_power`` per state-action pair.
    """

    algorithm: str = "q_learning"
    episodes: int = 3000
    eval_every: int = 50
    epsilon_scale: float = 1.0
    alpha_power: float = 0.6
    max_steps: int = 500
    layout: tuple[str, ...] = BACKGROUND_LAYOUT
    slip: float = 0.1
    gamma: float = 0.95


ALGORITHMS = {"sarsa": tabular.sarsa, "q_learning": tabular.q_learning}
SCHEDULES = (1.0, 10.0)  # epsilon = 1/k (the thesis's) and the slower 10/k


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
        mdp, episodes=config.episodes, seed=seed, epsilon=tabular.glie_epsilon(config.epsilon_scale),
        alpha_power=config.alpha_power, max_steps=config.max_steps, eval_every=config.eval_every,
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


@register_figure(
    "background/td-learning-curves",
    title="SARSA and Q-learning on a slippery grid world: error against the exact solution",
    notebook=NOTEBOOK,
    plot=plotting.plot_td_curves,
)
def td_curves(profile: str | None = None, base: TDConfig = TDConfig()) -> TDCurves:
    """Both algorithms under both GLIE schedules, ``budget("background")["td_seeds"]`` seeds each.

    ``base`` supplies the world (layout, slip, gamma) and the step sizes; the algorithms, the
    schedules (:data:`SCHEDULES`) and the budgets come from this function and the profile.
    """
    b = budget("background", profile)
    seeds = spawn_seeds(BASE_SEED + 1, b["td_seeds"])
    configs = {
        td_label(alg, scale): TDConfig(
            algorithm=alg, episodes=b["td_episodes"], eval_every=b["eval_every"], epsilon_scale=scale,
            alpha_power=base.alpha_power, max_steps=base.max_steps, layout=base.layout,
            slip=base.slip, gamma=base.gamma,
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


@register_figure(
    "background/greedy-policy",
    title="The optimal values and policy of the grid world, and the policies SARSA and Q-learning learned",
    notebook=NOTEBOOK,
    plot=plotting.plot_greedy_policies,
)
def greedy_policies(profile: str | None = None) -> TDCurves:
    """The data of :func:`td_curves` (cached), drawn as arrows on the grid."""
    return td_curves(profile)


# --- the ledger ------------------------------------------------------------------------------------


def sarsa_greedy_target_gap(samples: int = 10_000, seed: int = BASE_SEED) -> tuple[float, float]:
    """``max |SARSA target - Q-learning target|`` over random tables and transitions, when SARSA's
    ``a'`` is greedy, and (for contrast) when it is uniformly random."""
    rng = make_rng(seed)
    greedy_gap = random_gap = 0.0
    for _ in range(samples):
        Q = rng.standard_normal((5, 4))
        r, s_next, gamma = rng.standard_normal(), int(rng.integers(5)), float(rng.uniform(0, 1))
        q_target = tabular.q_learning_target(Q, r, s_next, gamma, False)
        greedy = int(np.argmax(Q[s_next]))
        greedy_gap = max(greedy_gap, abs(tabular.sarsa_target(Q, r, s_next, greedy, gamma, False) - q_target))
        random_gap = max(random_gap, abs(
            tabular.sarsa_target(Q, r, s_next, int(rng.integers(4)), gamma, False) - q_target))
    return float(greedy_gap), float(random_gap)


@register_claims("background", notebook=NOTEBOOK)
def claims(profile: str | None = None) -> list[ClaimRecord]:
    """C9, C10, C11 and the contraction of ``T*``, measured under ``profile``."""
    profile = current_profile(profile)
    dp = dp_convergence(profile)
    td = td_curves(profile)
    gamma = dp.config.gamma
    final_optimal = {k: v[:, -1] for k, v in td.policy_optimal.items()}
    thesis_runs = np.concatenate([v for k, v in final_optimal.items() if td.epsilon_scale[k] == 1.0])
    slower_runs = np.concatenate([v for k, v in final_optimal.items() if td.epsilon_scale[k] != 1.0])
    return [
        judge(
            id="background/C9",
            statement="Value iteration and policy iteration reach the same optimal values and "
            "optimal greedy policies; the closed form (2.17) equals iterated evaluation "
            "(Theorem 1, Algorithms 1-2)",
            source="thesis 002 sec. 2.1.5-2.2",
            measured=(float(dp.vi_pi_gap.max()), float(dp.vi_policy_gap.max()),
                      float(dp.evaluation_gap.max())),
            predicate=lambda m: max(m) <= 1e-8,
            fmt=lambda m: f"max |V_VI - V_PI| = {m[0]:.1e}, max |V^(VI policy) - V*| = {m[1]:.1e}, "
            f"max |closed - iterated| = {m[2]:.1e} over {len(dp.vi_pi_gap)} MDPs",
        ),
        judge(
            id="background/contraction",
            statement="The Bellman optimality operator is a max-norm contraction of modulus gamma",
            source="thesis 002 ch. 2 footnote 2",
            measured=float(dp.contraction_ratio.max()),
            predicate=lambda m: m <= gamma + 1e-12,
            fmt=lambda m: f"max ratio {m:.4f} (gamma = {gamma})",
        ),
        judge(
            id="background/C10",
            statement="SARSA with a greedy policy performs exactly the Q-learning update",
            source="thesis 002 sec. 2.4.2",
            measured=sarsa_greedy_target_gap(),
            predicate=lambda m: m[0] == 0.0,
            fmt=lambda m: f"max |target gap| = {m[0]:g} with greedy a' "
            f"(with a random a': {m[1]:.2f}) over 10,000 random transitions",
        ),
        judge(
            id="background/C11",
            statement="With the GLIE schedule epsilon = 1/t, tabular SARSA and Q-learning reach an "
            "optimal policy (tested within the profile's episode budget, t read as the episode "
            "number: this book's reading)",
            source="thesis 002 Def. 15, Algorithms 3-4",
            measured=float(thesis_runs.mean()),
            predicate=fraction_verdict,
            fmt=lambda m: f"optimal greedy policy in {m:.0%} of {len(thesis_runs)} runs after "
            f"{int(td.episodes[-1])} episodes (with epsilon = 10/k: {slower_runs.mean():.0%})",
        ),
    ]
