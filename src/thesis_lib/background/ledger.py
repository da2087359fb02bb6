"""The Background chapter's claims ledger: C9, C10 and C11 of the Part III spec, and the max-norm
contraction of thesis 002 ch. 2 footnote 2, each judged from the runs of
:mod:`thesis_lib.background.experiments`.

Every threshold is a named constant below, and each claim's declared tolerance (:data:`TOLERANCES`)
is written from those constants, so the table's words and the code agree.
"""

from __future__ import annotations

import numpy as np

from thesis_lib.background.experiments import (
    BASE_SEED,
    dp_convergence,
    td_curves,
)
from thesis_lib.core.claims import ClaimRecord, Verdict, fraction_verdict, judge
from thesis_lib.core.profiles import current_profile
from thesis_lib.core.seeding import make_rng
from thesis_lib.rl import tabular

# --- thresholds and declared tolerances -----------------------------------------------------------

#: C9: the largest of the three gaps (VI vs PI values, VI's greedy policy vs V*, closed form 2.17 vs
#: iterated evaluation) may be this large: the Part III spec's number (sec. 7, "to 1e-8"), applied here
#: to all three
C9_TOLERANCE = 1e-8
#: The contraction: the theorem's bound is gamma itself; this slack for float64 round-off in a ratio of
#: two max-norms is a choice
CONTRACTION_SLACK = 1e-12
#: C10: the two targets must agree exactly; the thesis says "exactly", and with a greedy a' both are
#: the same floating-point expression r + gamma max_a' Q(s', a')
C10_GAP = 0.0


def _sci(x: float) -> str:
    return f"{x:.0e}".replace("e-0", "e-")


#: Each claim's tolerance: what counts as agreement, and where the numbers come from.
TOLERANCES: dict[str, str] = {
    "background/C9": (
        f"largest of the three gaps ≤ {_sci(C9_TOLERANCE)}: a choice of this book's Part III "
        "(its 'to 1e-8'), used for all three"
    ),
    "background/contraction": (
        f"ratio ≤ γ + {_sci(CONTRACTION_SLACK)}: γ is the theorem's bound (footnote 2), the slack for "
        "float64 round-off a choice"
    ),
    "background/C10": (
        f"greedy-a' gap = {C10_GAP:g}, exactly: the thesis says 'exactly' and both targets are the same "
        "float expression"
    ),
    "background/C11": (
        "confirmed if every run of ε = 1/k ends with an optimal greedy policy, partly if some do, refuted "
        "if none; the episode budget is the profile's (a choice: GLIE promises the limit only)"
    ),
}


def c9_verdict(m: tuple[float, float, float]) -> bool:
    """C9 (thesis 002 Theorem 1, eq. 2.17) from (max |V_VI - V_PI|, max |V^(VI policy) - V*|,
    max |closed form - iterated|): every gap within ``C9_TOLERANCE``."""
    return max(m) <= C9_TOLERANCE


def contraction_verdict(m: tuple[float, float]) -> bool:
    """Thesis 002 ch. 2 footnote 2 from (largest ratio ||T*U - T*W|| / ||U - W||, gamma): the ratio is
    at most gamma, up to ``CONTRACTION_SLACK``."""
    ratio, gamma = m
    return ratio <= gamma + CONTRACTION_SLACK


def c10_verdict(m: tuple[float, float]) -> bool:
    """C10 (thesis 002 sec. 2.4.2) from (largest target gap with a greedy a', with a random a'): the
    greedy gap is ``C10_GAP``; the random one is shown for contrast and not judged."""
    return m[0] <= C10_GAP


def c11_verdict(fraction: float) -> Verdict:
    """C11 (thesis 002 Def. 15) from the share of runs with epsilon = 1/k that end with an optimal
    greedy policy: confirmed if all, refuted if none, partly otherwise."""
    return fraction_verdict(fraction)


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
            predicate=c9_verdict,
            tolerance=TOLERANCES["background/C9"],
            kind="check",  # Theorem 1 checked on exact answers: only a bug can fail it
            fmt=lambda m: (
                f"max |V_VI - V_PI| = {m[0]:.1e}, max |V^(VI policy) - V*| = {m[1]:.1e}, "
                f"max |closed - iterated| = {m[2]:.1e} over {len(dp.vi_pi_gap)} MDPs"
            ),
        ),
        judge(
            id="background/contraction",
            statement="The Bellman optimality operator is a max-norm contraction of modulus gamma",
            source="thesis 002 ch. 2 footnote 2",
            measured=(float(dp.contraction_ratio.max()), gamma),
            predicate=contraction_verdict,
            tolerance=TOLERANCES["background/contraction"],
            kind="check",  # a theorem, measured: only a bug can fail it
            fmt=lambda m: f"max ratio {m[0]:.4f} (gamma = {m[1]})",
        ),
        judge(
            id="background/C10",
            statement="SARSA with a greedy policy performs exactly the Q-learning update",
            source="thesis 002 sec. 2.4.2",
            measured=sarsa_greedy_target_gap(),
            predicate=c10_verdict,
            tolerance=TOLERANCES["background/C10"],
            kind="check",  # both targets are the same float expression: only a bug can fail it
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
            predicate=c11_verdict,
            tolerance=TOLERANCES["background/C11"],
            fmt=lambda m: (
                f"optimal greedy policy in {m:.0%} of {len(thesis_runs)} runs after "
                f"{int(td.episodes[-1])} episodes (with epsilon = 10/k: {slower_runs.mean():.0%})"
            ),
        ),
    ]
