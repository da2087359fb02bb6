"""The ledgers' predicates on made-up measurements, on both sides of every threshold (issue 21).

Part I (thesis 000 ch. 6): C5-C21 are judged by :func:`thesis_lib.pvf.experiments.claim_parts`
through :func:`thesis_lib.pvf.ledger.parts_verdict`; the tests here run those functions on both sides
of the thresholds they use (``CONVERGED_SHARE``, ``SIMILAR_RATIO``, ...), which the tolerances quote.
C1-C4 and C22-C25 are tested in ``test_pvf_experiments.py``. The Background's predicates (thesis 002
ch. 2) are at the end.
"""

import numpy as np
import pytest

from thesis_lib.background import ledger as background
from thesis_lib.core.claims import Verdict
from thesis_lib.pvf import experiments as pvf
from thesis_lib.pvf import ledger

SEEDS = 4
EPS = 1e-9  # "just": far below any threshold, far above float64 round-off of the means
N, P, S = ledger.NEAR_OPTIMAL, ledger.POOR, ledger.SIMILAR_RATIO
YES = ledger.CONVERGED_SHARE  # the smallest share of seeds that counts as converging
NO = ledger.CONVERGED_SHARE - 1 / SEEDS  # one seed fewer


def o(ratio: float, converged: float = 1.0, cycles: float = 0.0, period: int = 2) -> pvf.Outcome:
    """An outcome over ``SEEDS`` seeds: final/optimum ``ratio`` (optimum 1), the given share of seeds
    converged and the given share ending in a cycle of ``period``."""
    k = np.arange(SEEDS)
    return pvf.Outcome(
        k < round(converged * SEEDS),
        np.full(SEEDS, float(ratio)),
        np.where(k < round(cycles * SEEDS), period, 0),
        1.0,
    )


def block(id: str, ratios: list[float]) -> dict:
    return {(id, t): o(r) for t, r in enumerate(ratios)}


def verdict(cid: str, world: dict) -> Verdict:
    """The ledger's verdict on ``cid`` when the experiments turn out as ``world`` says; a lookup of an
    experiment the world leaves out fails, so each case lists every run its claim reads."""
    checks = pvf.claim_parts()[cid](lambda id, target: world[(id, target)])
    return ledger.parts_verdict(("", checks))


# claim: (a world just inside every threshold, changes that each move one part just outside,
#         a world with every part outside, or None for all the changes together)
CASES = {
    "C5": (
        {("sa-domain", 0): o(N + EPS, YES), ("distance", 0): o(0.1), ("random-walk", 0): o(N)},
        [
            {("sa-domain", 0): o(N + EPS, NO)},
            {("sa-domain", 0): o(N - EPS, YES)},
            {("random-walk", 0): o(N + EPS)},
        ],
        {("sa-domain", 0): o(N - EPS, NO), ("distance", 0): o(0.1), ("random-walk", 0): o(N)},
    ),
    "C6": (
        {("sa-0.50", 0): o(0.8, YES), ("sa-domain", 0): o(0.8)},  # "slightly below" includes equal
        [{("sa-0.50", 0): o(0.8, NO)}, {("sa-domain", 0): o(0.8 - EPS)}],
        None,
    ),
    "C7": (
        {("sa-0.25", 0): o(0.5, NO), ("sa-0.50", 0): o(0.5 + EPS)},
        [{("sa-0.25", 0): o(0.5, YES)}, {("sa-0.50", 0): o(0.5)}],
        None,
    ),
    "C8": (
        {("averaged-0.10", 0): o(0.6, NO), ("sa-0.25", 0): o(0.6 - EPS)},
        [{("averaged-0.10", 0): o(0.6, YES)}, {("sa-0.25", 0): o(0.6)}],
        None,
    ),
    "C9": (
        {
            ("gamma-0.10", 0): o(N + EPS, YES),
            ("sa-0.50", 0): o(N + EPS),  # "best" includes a tie
            ("sa-0.25", 0): o(0.5),
            ("averaged-0.10", 0): o(0.5),
        },
        [
            {("gamma-0.10", 0): o(N + EPS, NO)},
            {("gamma-0.10", 0): o(N - EPS, YES), ("sa-0.50", 0): o(0.5)},
            {("averaged-0.10", 0): o(N + 2 * EPS)},
        ],
        {
            ("gamma-0.10", 0): o(N - EPS, NO),
            ("sa-0.50", 0): o(N),
            ("sa-0.25", 0): o(0.5),
            ("averaged-0.10", 0): o(0.5),
        },
    ),
    "C10": ({("gamma-0.10-k3", 0): o(N + EPS)}, [{("gamma-0.10-k3", 0): o(N - EPS)}], None),
    "C11": (
        {("gamma-0.10-directed", 0): o(0.5 + S - EPS), ("gamma-0.10", 0): o(0.5)},
        [{("gamma-0.10-directed", 0): o(0.5 + S + EPS)}, {("gamma-0.10-directed", 0): o(0.5 - S - EPS)}],
        None,
    ),
    "C12": (
        {("goal-domain", 0): o(N + EPS, YES)},
        [{("goal-domain", 0): o(N + EPS, NO)}, {("goal-domain", 0): o(N - EPS, YES)}],
        {("goal-domain", 0): o(N - EPS, NO)},
    ),
    "C13": (
        {("goal-domain", 1): o(N + EPS, YES)},
        [{("goal-domain", 1): o(N + EPS, NO)}, {("goal-domain", 1): o(N - EPS, YES)}],
        {("goal-domain", 1): o(N - EPS, NO)},
    ),
    "C14": (
        {("goal-domain-wall", 0): o(0.5, NO), ("goal-domain", 0): o(0.5 + EPS), ("goal-domain", 1): o(0.9)},
        [{("goal-domain-wall", 0): o(0.5, YES)}, {("goal-domain", 0): o(0.5)}],
        None,
    ),
    "C15": (
        {("goal-domain", 2): o(P - EPS, NO, cycles=ledger.CYCLE_SHARE), ("goal-domain", 1): o(P)},
        [
            {("goal-domain", 2): o(P - EPS, YES, cycles=ledger.CYCLE_SHARE)},
            {("goal-domain", 2): o(P - EPS, NO, cycles=ledger.CYCLE_SHARE - 1 / SEEDS)},
            {("goal-domain", 2): o(P - EPS, NO, cycles=1.0, period=3)},  # a cycle, but not a 2-cycle
            {
                ("goal-domain", 2): o(P + EPS, NO, cycles=ledger.CYCLE_SHARE),
                ("goal-domain", 1): o(P + 2 * EPS),
            },
            {("goal-domain", 1): o(P - EPS)},
        ],
        {("goal-domain", 2): o(P + EPS, YES), ("goal-domain", 1): o(P + EPS)},
    ),
    "C16": (
        block("goal-domain-1n", [P - EPS] * ledger.ALMOST_ALL + [0.9] * (9 - ledger.ALMOST_ALL)),
        [
            block(
                "goal-domain-1n",
                [P - EPS] * (ledger.ALMOST_ALL - 1) + [P + EPS] + [0.9] * (9 - ledger.ALMOST_ALL),
            )
        ],
        None,
    ),
    "C17": (
        {
            ("goal-policy-0.50", 0): o(0.3 + S - EPS),
            ("goal-domain", 2): o(0.3),
            ("goal-policy-0.30", 0): o(0.3 + S),
            ("goal-policy-0.10", 0): o(0.3),
        },
        [
            {("goal-policy-0.50", 0): o(0.3 - S - EPS)},
            {("goal-policy-0.30", 0): o(0.3 + S - EPS)},  # a tie with ε = 0.5 is not "beats"
            {("goal-policy-0.10", 0): o(0.3 + S)},  # a tie with ε = 0.3 is not "worse"
        ],
        {
            ("goal-policy-0.50", 0): o(0.3 - S - EPS),
            ("goal-domain", 2): o(0.3),
            ("goal-policy-0.30", 0): o(0.3),
            ("goal-policy-0.10", 0): o(0.3),
        },
    ),
    "C18": (
        {**block("goal-policy-1n", [0.5 + EPS] * 9), **block("goal-domain-1n", [0.5] * 9)},
        [block("goal-policy-1n", [0.5] * 9)],
        None,
    ),
    "C19": (
        {("tilt-towards", 0): o(N + EPS, YES)},
        [{("tilt-towards", 0): o(N + EPS, NO)}, {("tilt-towards", 0): o(N - EPS, YES)}],
        {("tilt-towards", 0): o(N - EPS, NO)},
    ),
    "C20": (
        {("tilt-against", 0): o(P - EPS, YES)},
        [{("tilt-against", 0): o(P - EPS, NO)}, {("tilt-against", 0): o(P + EPS, YES)}],
        {("tilt-against", 0): o(P + EPS, NO)},
    ),
    "C21": (
        {
            ("tilt-against-0.75", 0): o(0.5),
            ("tilt-against-0.50", 0): o(0.5 + EPS),
            ("tilt-against-0.10", 0): o(N),
        },
        [{("tilt-against-0.50", 0): o(0.5)}, {("tilt-against-0.10", 0): o(N - EPS)}],
        None,
    ),
}


def test_every_claim_judged_by_its_parts_has_a_case():
    assert set(CASES) == set(pvf.claim_parts())


@pytest.mark.parametrize("cid", sorted(CASES, key=lambda c: int(c[1:])))
def test_parts_claims_on_both_sides_of_each_threshold(cid):
    inside, changes, outside = CASES[cid]
    assert verdict(cid, inside) is Verdict.CONFIRMED
    one_part = len(pvf.claim_parts()[cid](lambda id, target: inside[(id, target)])) == 1
    for change in changes:  # one part just outside: partly (refuted for a one-part claim)
        assert verdict(cid, {**inside, **change}) is (Verdict.REFUTED if one_part else Verdict.PARTLY), change
    if outside is None:
        outside = {k: v for change in changes for k, v in change.items()}
    assert verdict(cid, {**inside, **outside}) is Verdict.REFUTED


def seeds(ratios, converged) -> pvf.Outcome:
    """An outcome with one final/optimum and one convergence flag per seed (optimum 1)."""
    n = len(ratios)
    return pvf.Outcome(np.array(converged, dtype=bool), np.array(ratios, dtype=float), np.zeros(n, int), 1.0)


def test_c3_and_c4_turn_on_the_converged_share_by_its_interval_over_seeds():
    none, all_ = seeds([0.4] * 10, [False] * 10), seeds([0.4] * 10, [True] * 10)
    half = seeds([0.4] * 10, [True] * 5 + [False] * 5)
    assert ledger.c4_verdict(none) is Verdict.CONFIRMED and ledger.c4_verdict(all_) is Verdict.REFUTED
    assert ledger.c4_verdict(half) is Verdict.INCONCLUSIVE  # Wilson over 10 seeds straddles 50%
    assert ledger.c4_verdict(seeds([0.4] * 4, [False] * 4)) is Verdict.UNDERPOWERED
    assert ledger.c3_verdict((none, ledger.C3_FLAT - EPS)) is Verdict.CONFIRMED
    assert ledger.c3_verdict((all_, ledger.C3_FLAT - EPS)) is Verdict.PARTLY


def test_the_ledger_judges_each_part_by_its_interval_over_seeds():
    rng = np.random.default_rng(0)
    spread = lambda mean: np.clip(mean + rng.normal(0, 0.02, 10), 0, None)  # noqa: E731
    good = seeds(spread(0.97), [True] * 10)
    parts = pvf.claim_parts(pvf.IntervalRules)
    world = {("goal-domain", 0): good}
    assert ledger.parts_verdict(("", parts["C12"](lambda id, t: world[(id, t)]))) is Verdict.CONFIRMED
    world = {("goal-domain", 0): seeds(spread(0.9), [True] * 10)}  # straddles "near-optimal"
    assert ledger.parts_verdict(("", parts["C12"](lambda id, t: world[(id, t)]))) is Verdict.INCONCLUSIVE
    alike = {("gamma-0.10-directed", 0): seeds(spread(0.8), [True] * 10), ("gamma-0.10", 0): good}
    assert ledger.parts_verdict(("", parts["C11"](lambda id, t: alike[(id, t)]))) is Verdict.REFUTED
    assert ledger._parts_text(("x", (Verdict.INCONCLUSIVE, Verdict.CONFIRMED))) == "x (parts ?✓)"


def test_c2_turns_on_the_jump_factor_and_the_smoothness_order():
    jumps_in, jumps_out = (ledger.C2_JUMP_FACTOR * 0.1 + EPS, 0.1), (ledger.C2_JUMP_FACTOR * 0.1 - EPS, 0.1)
    rough_in, rough_out = (0.1, 0.1 + EPS, 0.2), (0.1, 0.1, 0.2)  # a tie with the corner goal is not "less"
    assert ledger.c2_verdict((jumps_in, rough_in)) is Verdict.CONFIRMED
    assert ledger.c2_verdict((jumps_out, rough_in)) is Verdict.PARTLY
    assert ledger.c2_verdict((jumps_in, rough_out)) is Verdict.PARTLY
    assert ledger.c2_verdict((jumps_out, rough_out)) is Verdict.REFUTED


def test_every_part_i_claim_declares_a_tolerance_with_its_numbers():
    assert list(ledger.TOLERANCES) == list(pvf.CLAIM_TEXT)
    assert all(text.strip() for text in ledger.TOLERANCES.values())
    tol = ledger.TOLERANCES
    assert f"±{ledger.C1_TOLERANCE:g}" in tol["C1"] and f"±{ledger.PRINTED_PRECISION:g}" in tol["C1"]
    assert f"{ledger.CONVERGED_SHARE:.0%}" in tol["C4"] and f"{ledger.C3_FLAT:g}" in tol["C3"]
    assert (
        f"wholly above {N:g}" in tol["C12"]
        and f"wholly below {P:g}" in tol["C20"]
        and f"±{S:g}" in tol["C11"]
    )
    assert f"at least {ledger.ALMOST_ALL} of the 9" in tol["C16"] and f"< {ledger.C24_SINE:g}" in tol["C24"]
    for cid in ledger.TOLERANCES:
        # every threshold says where it comes from; an ordering has none (the interval against 0)
        assert "choice" in tol[cid] or ledger._ORDER in tol[cid], cid


# --- Background (thesis 002 ch. 2) --------------------------------------------------------------------


def test_background_c9_on_both_sides_of_its_tolerance():
    t = background.C9_TOLERANCE
    assert background.c9_verdict((t, 0.0, 0.0)) and background.c9_verdict((0.0, 0.0, t))
    for k in range(3):
        gaps = [0.0, 0.0, 0.0]
        gaps[k] = t * (1 + 1e-6)
        assert not background.c9_verdict(tuple(gaps))


def test_background_contraction_on_both_sides_of_gamma():
    slack = background.CONTRACTION_SLACK
    assert background.contraction_verdict((0.9, 0.9))
    assert background.contraction_verdict((0.9 + slack / 2, 0.9))
    assert not background.contraction_verdict((0.9 + 2 * slack, 0.9))
    assert background.contraction_verdict((0.5, 0.5)) and not background.contraction_verdict((0.51, 0.5))


def test_background_c10_wants_an_exact_match():
    assert background.c10_verdict((background.C10_GAP, 2.0))  # the random a' is shown, not judged
    assert not background.c10_verdict((5e-324, 0.0))  # the smallest float64 above zero already fails
    assert background.sarsa_greedy_target_gap(samples=200)[0] == background.C10_GAP


def test_background_c11_is_confirmed_only_when_every_run_is_optimal():
    assert background.c11_verdict(1.0) is Verdict.CONFIRMED
    assert background.c11_verdict(1 - 1 / 64) is Verdict.PARTLY
    assert background.c11_verdict(1 / 64) is Verdict.PARTLY
    assert background.c11_verdict(0.0) is Verdict.REFUTED


def test_every_background_claim_declares_a_tolerance_with_its_numbers():
    tol = background.TOLERANCES
    assert set(tol) == {"background/C9", "background/contraction", "background/C10", "background/C11"}
    assert all(text.strip() for text in tol.values())
    assert "1e-8" in tol["background/C9"] and "1e-12" in tol["background/contraction"]
    assert background._sci(background.C9_TOLERANCE) == "1e-8"


def test_background_ledger_records_carry_their_declared_tolerances():
    # Part I's claims() needs every transfer run (about 2 minutes under smoke): the notebook tests cover it
    records = background.claims("smoke")
    assert [r.id for r in records] == list(background.TOLERANCES)
    assert all(r.tolerance == background.TOLERANCES[r.id] for r in records)


def test_readings_set_the_means_verdict_beside_the_intervals_on_the_same_runs(monkeypatch):
    rng = np.random.default_rng(1)
    # every experiment converges on 10 seeds, with final/optimum spread around 0.91: by the means
    # near-optimal, by the interval over seeds undecided
    world = lambda id, target=0, profile=None: seeds(0.91 + rng.normal(0, 0.05, 10), [True] * 10)  # noqa: E731
    monkeypatch.setattr(ledger, "outcome", world)
    readings = ledger.readings("smoke")
    assert set(readings) == set(pvf.claim_parts())
    means, intervals = readings["C12"]
    assert means is Verdict.CONFIRMED and intervals is Verdict.INCONCLUSIVE
