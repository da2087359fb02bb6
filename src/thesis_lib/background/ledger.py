"""The Background chapter's claims ledger: C9, C10 and C11 of the Part III spec, and the max-norm
contraction of thesis 002 ch. 2 footnote 2, each judged from the runs of
:mod:`thesis_lib.background.experiments`.
"""

from __future__ import annotations

import numpy as np

from thesis_lib.background.experiments import (
    BASE_SEED,
    dp_convergence,
    td_curves,
)
from thesis_lib.core.claims import ClaimRecord, fraction_verdict, judge
from thesis_lib.core.profiles import current_profile
from thesis_lib.core.seeding import make_rng
from thesis_lib.rl import tabular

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
        random_gap = max(
            random_gap, abs(tabular.sarsa_target(Q, r, s_next, int(rng.integers(4)), gamma, False) - q_target)
        )
    return float(greedy_gap), float(random_gap)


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
            measured=(
                float(dp.vi_pi_gap.max()),
                float(dp.vi_policy_gap.max()),
                float(dp.evaluation_gap.max()),
            ),
            predicate=lambda m: max(m) <= 1e-8,
            fmt=lambda m: (
                f"max |V_VI - V_PI| = {m[0]:.1e}, max |V^(VI policy) - V*| = {m[1]:.1e}, "
                f"max |closed - iterated| = {m[2]:.1e} over {len(dp.vi_pi_gap)} MDPs"
            ),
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
            fmt=lambda m: (
                f"max |target gap| = {m[0]:g} with greedy a' "
                f"(with a random a': {m[1]:.2f}) over 10,000 random transitions"
            ),
        ),
        judge(
            id="background/C11",
            statement="With the GLIE schedule epsilon = 1/t, tabular SARSA and Q-learning reach an "
            "optimal policy (tested within the profile's episode budget, t read as the episode "
            "number: this book's reading)",
            source="thesis 002 Def. 15, Algorithms 3-4",
            measured=float(thesis_runs.mean()),
            predicate=fraction_verdict,
            fmt=lambda m: (
                f"optimal greedy policy in {m:.0%} of {len(thesis_runs)} runs after "
                f"{int(td.episodes[-1])} episodes (with epsilon = 10/k: {slower_runs.mean():.0%})"
            ),
        ),
    ]
