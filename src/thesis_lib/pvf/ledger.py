"""Part I's claims ledger (claims C1-C25 of the Part I spec), judged from the runs of
:mod:`thesis_lib.pvf.experiments`, and :func:`precompute`, which starts every transfer run of the
Part, two processes at a time.

Every threshold a verdict uses is a named constant below, and each claim's declared tolerance
(:data:`TOLERANCES`) is written from those constants, so the table's words and the code agree.
"""

from __future__ import annotations

import numpy as np

from thesis_lib.core.claims import ClaimRecord, Verdict, all_of, judge
from thesis_lib.core.profiles import current_profile
from thesis_lib.core.runner import warm_cache
from thesis_lib.pvf.domain import three_rooms
from thesis_lib.pvf.experiments import (
    ALMOST_ALL,
    BASE,
    BLOCK_TARGETS,
    CLAIM_TEXT,
    CONVERGED_SHARE,
    CYCLE_SHARE,
    EXPERIMENTS,
    NEAR_OPTIMAL,
    POOR,
    SIMILAR_RATIO,
    THESIS_BLOCK_RANGE,
    IntervalRules,
    _rooms,
    _wall_jumps,
    claim_parts,
    exact_values,
    experiment,
    optima_table,
    outcome,
    projection_residual,
    runs,
    seeds,
    structural_checks,
    transfer_run,
)
from thesis_lib.rl import tabular


def precompute(profile: str | None = None) -> int:
    """Run every experiment of the Part side by side and cache it; the pages then only read results."""
    calls = [(transfer_run, experiment(id, profile), seed) for id in EXPERIMENTS for seed in seeds(profile)]
    calls.sort(key=lambda call: -len(call[1].targets))  # longest first
    return warm_cache(calls, desc="Part I experiments")


# --- thresholds ---------------------------------------------------------------------------------------

#: C1's tolerance: the spec's (sec. 7, "Tolerance: ±0.005"), a choice for a metric the thesis uses but
#: does not define (spec sec. 3.5); the thesis prints three decimals, whose rounding is ±0.0005.
C1_TOLERANCE, PRINTED_PRECISION = 0.005, 0.0005
#: C2: a wall is "visible" in V* when |ΔV*| across it is on average more than this many times the
#: |ΔV*| between open neighbours (a choice; the thesis only looks at Fig. 6.2)
C2_JUMP_FACTOR = 2
#: C3: "flat" means the learned values spread less than half as much as V* (a choice)
C3_FLAT = 0.5
#: C22, C23, C25: identities of linear algebra, checked to float64 noise (measured far below these);
#: C24: "nearly the same subspace" is a largest principal angle with sine below 0.1 (a choice)
C22_TOLERANCE, C23_TOLERANCE, C25_TOLERANCE, C24_SINE = 1e-8, 1e-10, 1e-10, 0.1

# --- declared tolerances --------------------------------------------------------------------------------


def _sci(x: float) -> str:
    return f"{x:.0e}".replace("e-0", "e-")


#: LSPI's iteration budget, the thesis's 16 in every experiment (sec. 6.1; spec sec. 2.2)
_MAX_ITER = max(e.lspi.max_iter for e in EXPERIMENTS.values())

_SHARE = (
    f"{CONVERGED_SHARE:.0%} (the share of seeds converging within {_MAX_ITER} LSPI iterations, by its 95% "
    "Wilson interval over seeds; a choice; the thesis's iteration counts are not compared)"
)
_CONVERGES = f"'converges' = wholly above {_SHARE}"
_STUCK = f"'no convergence' = wholly below {_SHARE}"
_NEAR = (
    "'near-optimal' = the 95% t interval over seeds of final/optimum wholly above "
    f"{NEAR_OPTIMAL:g} (a choice)"
)
_POOR_RULE = f"the 95% t interval over seeds of final/optimum wholly below {POOR:g} (a choice)"
_POOR = f"'poor' = {_POOR_RULE}"
_ORDER = (
    "orderings by the 95% Welch-Hsu interval over seeds of the difference of means: wholly on the claimed "
    "side of 0 holds, wholly on the other fails, else inconclusive; every "
    "part underpowered on fewer than 5 seeds"
)


_LINEAR = "a choice for an identity of linear algebra, orders of magnitude above float64 round-off"

#: Each claim's tolerance: what counts as agreement, and where the numbers come from.
#: the rows that are identities of linear algebra (C22, C23, C25): only a bug can fail them, so they
#: are checks of the code, not claims (:mod:`thesis_lib.core.claims`)
CODE_CHECKS = ("C22", "C23", "C25")
TOLERANCES: dict[str, str] = {
    "C1": (
        f"±{C1_TOLERANCE:g} on the largest gap (five goals and the block's two ends): a choice "
        f"for a metric the thesis does not define; the thesis prints three decimals "
        f"(±{PRINTED_PRECISION:g})"
    ),
    "C2": (
        f"mean |ΔV*| across walls > {C2_JUMP_FACTOR:g} × between open neighbours, and both the wall-side "
        "and the interior goal with more of V* outside 24 topology PVFs than the corner goal, no margin "
        "(choices: the thesis judges by eye)"
    ),
    "C3": f"{_STUCK}; 'nearly flat' = spread of V̂ < {C3_FLAT:g} × spread of V* (a choice)",
    "C4": _STUCK,
    "C5": f"{_CONVERGES}; {_NEAR}; 'best' = mean final above both other domain graphs'; {_ORDER}",
    "C6": (
        f"{_CONVERGES}; 'slightly below' = mean final ≤ the domain SA graph's ('slightly' is not "
        f"tested); {_ORDER}"
    ),
    "C7": f"{_STUCK}; 'worse' = mean final below ε = 0.5's; {_ORDER}",
    "C8": f"{_STUCK}; 'much better' = mean final above ε = 0.25's ('much' is not tested); {_ORDER}",
    "C9": f"{_CONVERGES}; {_NEAR}; 'best' = mean final ≥ each other policy graph's; {_ORDER}",
    "C10": _NEAR,
    "C11": f"'very similar' = the 95% interval of the difference of mean final/optimum wholly within "
    f"±{SIMILAR_RATIO:g} (a choice)",
    "C12": f"{_CONVERGES}; {_NEAR}",
    "C13": f"{_CONVERGES}; {_NEAR}",
    "C14": f"{_STUCK}; 'worse' = mean final/optimum below both settings 1 and 2; {_ORDER}",
    "C15": (
        f"{_STUCK}; '2-cycle' = at least {CYCLE_SHARE:.0%} of seeds end in a cycle of period 2 (a "
        f"choice); 'very poor' = {_POOR_RULE}; 'worse than setting 2' in final/optimum; {_ORDER}"
    ),
    "C16": (
        f"'almost all' = poor on at least {ALMOST_ALL} of the {len(BLOCK_TARGETS)} targets (a choice); "
        f"{_POOR}"
    ),
    "C17": (
        f"'as poor as' = the interval of the difference of final/optimum wholly within ±{SIMILAR_RATIO:g} (a "
        f"choice); 'beats' and 'worse' in final/optimum; {_ORDER}"
    ),
    "C18": f"mean final/optimum over the {len(BLOCK_TARGETS)} targets above the domain PVFs'; {_ORDER}",
    "C19": f"{_CONVERGES}; {_NEAR}",
    "C20": f"{_CONVERGES}; {_POOR}",
    "C21": f"'improves' = final/optimum rising from ε = 0.75 to 0.5 to 0.1; {_ORDER}; {_NEAR}",
    "C22": f"largest difference < {_sci(C22_TOLERANCE)}: {_LINEAR}",
    "C23": f"largest change < {_sci(C23_TOLERANCE)}: {_LINEAR}",
    "C24": (
        f"sine of the largest principal angle < {C24_SINE:g}: a choice ('similar', sec. 6.1.3, gives no "
        "number)"
    ),
    "C25": f"largest error < {_sci(C25_TOLERANCE)}: {_LINEAR}",
}

# --- verdicts -------------------------------------------------------------------------------------------


def c1_verdict(m: tuple[float, float, int, int]) -> bool:
    """C1 from (largest gap to the five goals, gap of the block's ends, goals within the printed
    precision, goals): both gaps within the spec's tolerance."""
    return max(m[0], m[1]) <= C1_TOLERANCE


def c2_verdict(m) -> Verdict:
    """((mean |dV*| across walls, between open neighbours), (outside-PVF parts of V* at the three
    goals)): V* jumps across walls by more than ``C2_JUMP_FACTOR`` times as much as between neighbours,
    and the goals by a wall are less smooth than the corner goal; partly with one of the two."""
    (across, between), (corner, wall, interior) = m
    return _verdict((across > C2_JUMP_FACTOR * between, min(wall, interior) > corner))


def c3_verdict(m) -> Verdict:
    """(outcome of LSPI on the Euclidean graph, spread of V-hat over spread of V*): no convergence to
    the optimum (by the interval over seeds) and a flat value function; partly with one of the two."""
    return all_of(IntervalRules.stuck(m[0]), Verdict.CONFIRMED if m[1] < C3_FLAT else Verdict.REFUTED)


def c4_verdict(o) -> Verdict:
    """The random-walk graph's LSPI outcome: it does not converge to the optimum (by the interval over
    seeds)."""
    return IntervalRules.stuck(o)


def _as_verdict(part: bool | Verdict) -> Verdict:
    if isinstance(part, Verdict):
        return part
    return Verdict.CONFIRMED if part else Verdict.REFUTED


def parts_verdict(m: tuple[str, tuple]) -> Verdict:
    """C5-C21 from (description, each part of the claim, by
    :func:`~thesis_lib.pvf.experiments.claim_parts`: a verdict under the ledger's
    :class:`~thesis_lib.pvf.experiments.IntervalRules`, a truth value under the ablation's means):
    :func:`~thesis_lib.core.claims.all_of` the parts."""
    return all_of(*map(_as_verdict, m[1]))


def c22_verdict(x: float) -> bool:
    """The largest difference between P's and the Laplacian's eigenvectors, below ``C22_TOLERANCE``."""
    return x < C22_TOLERANCE


def c23_verdict(x: float) -> bool:
    """The largest change of the directed Laplacian with epsilon, below ``C23_TOLERANCE``."""
    return x < C23_TOLERANCE


def c24_verdict(x: float) -> bool:
    """The sine of the largest principal angle between the two 24-PVF subspaces, below ``C24_SINE``."""
    return x < C24_SINE


def c25_verdict(x: float) -> bool:
    """Petrik's identity's largest error, below ``C25_TOLERANCE``."""
    return x < C25_TOLERANCE


def _verdict(parts: tuple[bool, ...]):
    """Confirmed when every part of a claim holds, refuted when none does, partly otherwise."""
    return Verdict.CONFIRMED if all(parts) else (Verdict.PARTLY if any(parts) else Verdict.REFUTED)


# --- the ledger -----------------------------------------------------------------------------------------


#: how a part shows in the measured text: holds, fails, cannot decide, too few seeds
_MARKS = {Verdict.CONFIRMED: "✓", Verdict.REFUTED: "✗", Verdict.INCONCLUSIVE: "?", Verdict.UNDERPOWERED: "·"}


def _parts_text(m: tuple[str, tuple]) -> str:
    return f"{m[0]} (parts {''.join(_MARKS[_as_verdict(c)] for c in m[1])})"


def readings(profile: str | None = None) -> dict[str, tuple[Verdict, Verdict]]:
    """For C5-C21, the verdict by means over seeds with no margin
    (:class:`~thesis_lib.pvf.experiments.MeanRules`: the ledger's rule before it judged by intervals, and
    the ablation's) and the ledger's by intervals over seeds
    (:class:`~thesis_lib.pvf.experiments.IntervalRules`), on the same runs."""
    profile = current_profile(profile)

    def get(id: str, target: int = 0):
        return outcome(id, target, profile)

    means, intervals = claim_parts(), claim_parts(IntervalRules)
    return {
        cid: (parts_verdict(("", means[cid](get))), parts_verdict(("", intervals[cid](get)))) for cid in means
    }


def claims(profile: str | None = None) -> list:
    """The ledger of Part I: claims C1-C25 of the spec (sec. 7), measured under ``profile``."""
    profile = current_profile(profile)
    records: list[ClaimRecord] = []

    def add(cid: str, measured, predicate, tolerance: str, fmt=str) -> None:
        statement, source, thesis_value = CLAIM_TEXT[cid]
        kind = "check" if cid in CODE_CHECKS else "claim"
        records.append(
            judge(
                id=cid,
                statement=statement,
                source=source,
                thesis_value=thesis_value,
                tolerance=tolerance,
                measured=measured,
                predicate=predicate,
                fmt=fmt,
                kind=kind,
            )
        )

    table = optima_table(profile)
    gaps = [abs(o - t) for o, t in zip(table.ours, table.thesis)]
    block_gap = max(
        abs(min(table.block) - THESIS_BLOCK_RANGE[0]), abs(max(table.block) - THESIS_BLOCK_RANGE[1])
    )
    add(
        "C1",
        (max(gaps), block_gap, sum(g <= PRINTED_PRECISION for g in gaps), len(gaps)),
        c1_verdict,
        TOLERANCES["C1"],
        lambda m: (
            f"largest gap {m[0]:.4f} (five goals), block ends off by {m[1]:.4f}; at the thesis's printed "
            f"precision (±{PRINTED_PRECISION}) {m[2]} of {m[3]} goals match"
        ),
    )

    base, wall, interior = (three_rooms(_rooms(g)) for g in ((11, 30), (11, 20), (8, 27)))
    jumps = _wall_jumps(exact_values(BASE), base)
    rough = [projection_residual(tabular.value_iteration(d.mdp).values, d) for d in (base, wall, interior)]
    add(
        "C2",
        (jumps, rough),
        c2_verdict,
        TOLERANCES["C2"],
        lambda m: (
            f"mean |ΔV*| across walls {m[0][0]:.4f} vs {m[0][1]:.4f} between open neighbours; part of V* "
            f"outside 24 topology PVFs: goal (11, 30) {m[1][0]:.3f}, (11, 20) {m[1][1]:.3f}, "
            f"(8, 27) {m[1][2]:.3f}"
        ),
    )

    distance = outcome("distance", 0, profile)
    flat = np.mean([np.std(r.targets[0].values[:-1]) for r in runs("distance", profile)]) / np.std(
        exact_values(BASE)[:-1]
    )
    add(
        "C3",
        (distance, flat),
        c3_verdict,
        TOLERANCES["C3"],
        lambda m: f"{m[0].describe()}; spread of V̂ / spread of V* = {m[1]:.2f}",
    )
    walk = outcome("random-walk", 0, profile)
    add("C4", walk, c4_verdict, TOLERANCES["C4"], lambda o: o.describe())

    get = lambda id, target: outcome(id, target, profile)  # noqa: E731
    main = {
        "C5": ("sa-domain", 0),
        "C6": ("sa-0.50", 0),
        "C7": ("sa-0.25", 0),
        "C8": ("averaged-0.10", 0),
        "C9": ("gamma-0.10", 0),
        "C10": ("gamma-0.10-k3", 0),
        "C11": ("gamma-0.10-directed", 0),
        "C12": ("goal-domain", 0),
        "C13": ("goal-domain", 1),
        "C14": ("goal-domain-wall", 0),
        "C15": ("goal-domain", 2),
        "C19": ("tilt-towards", 0),
        "C20": ("tilt-against", 0),
    }
    for cid, parts in claim_parts(IntervalRules).items():
        checks = parts(get)
        if cid in main:
            text = get(*main[cid]).describe()
        elif cid == "C16":
            text = "final / optimum per target " + ", ".join(
                f"{get('goal-domain-1n', t).ratio.mean():.2f}" for t in range(len(BLOCK_TARGETS))
            )
        elif cid == "C17":
            text = "final / optimum: domain {:.2f}, ε 0.5 {:.2f}, 0.3 {:.2f}, 0.1 {:.2f}".format(
                get("goal-domain", 2).ratio.mean(),
                *(get(f"goal-policy-{e:.2f}", 0).ratio.mean() for e in (0.5, 0.3, 0.1)),
            )
        elif cid == "C18":
            text = "mean final / optimum over the nine targets: policy {:.2f}, domain {:.2f}".format(
                *(
                    np.mean([get(i, t).ratio.mean() for t in range(len(BLOCK_TARGETS))])
                    for i in ("goal-policy-1n", "goal-domain-1n")
                )
            )
        else:  # C21
            text = "final / optimum: ε 0.75 {:.2f}, 0.5 {:.2f}, 0.1 {:.2f}".format(
                *(get(f"tilt-against-{e:.2f}", 0).ratio.mean() for e in (0.75, 0.5, 0.1))
            )
        add(cid, (text, checks), parts_verdict, TOLERANCES[cid], _parts_text)

    checks = structural_checks(profile)
    add("C22", checks.p_vs_laplacian, c22_verdict, TOLERANCES["C22"], lambda x: f"largest difference {x:.1e}")
    add(
        "C23",
        checks.epsilon_independence,
        c23_verdict,
        TOLERANCES["C23"],
        lambda x: f"max |L(0.1) − L(0.9)| = {x:.1e}",
    )
    add(
        "C24",
        checks.directed_subspace,
        c24_verdict,
        TOLERANCES["C24"],
        lambda x: f"sine of the largest principal angle between the 24-PVF subspaces: {x:.3f}",
    )
    add("C25", checks.petrik, c25_verdict, TOLERANCES["C25"], lambda x: f"max error {x:.1e}")
    order = list(CLAIM_TEXT)
    return sorted(records, key=lambda r: order.index(r.id))
