"""Part II's claims ledger (thesis 001, spec sec. 9): every predicate on made-up measurements, on both
sides of each threshold, and every row's declared tolerance. Nothing here trains an agent."""

import ast
import inspect

import numpy as np
import pytest

from thesis_lib.core.claims import Verdict
from thesis_lib.navigation import ledger

C, P, R, N = Verdict.CONFIRMED, Verdict.PARTLY, Verdict.REFUTED, Verdict.NOT_TESTABLE


def test_at_least_allows_float_rounding_only():
    assert ledger._at_least(0.3 - 0.2, 0.1)  # 0.09999999999999998: a rise of exactly ten points
    assert not ledger._at_least(0.1 - 1e-6, 0.1)
    assert not ledger._at_least(float("nan"), 0.0)


@pytest.mark.parametrize(
    "counts, finite, expected",
    [
        (ledger.C1_TOTALS, True, True),
        ((ledger.C1_TOTALS[0] + 1, ledger.C1_TOTALS[1]), True, False),
        ((ledger.C1_TOTALS[0], ledger.C1_TOTALS[1] - 1), True, False),
        (ledger.C1_TOTALS, np.False_, False),
    ],
)
def test_c1_needs_both_exact_totals_and_finite_losses(counts, finite, expected):
    assert ledger.c1_verdict((counts, finite)) is expected


@pytest.mark.parametrize(
    "m, expected",
    [
        ((ledger.LEARNED, 0.0, 0.0), C),  # at the threshold
        ((np.mean([0.4, 0.6]), 0.0, 0.0), C),
        ((ledger.LEARNED - 0.01, 0.2, 0.3), P),  # a rise of exactly LEARNING_RISE, float-rounded below it
        ((ledger.LEARNED - 0.01, 0.2, 0.29), R),
        ((float("nan"), 0.0, 0.1), P),
    ],
)
def test_c2_c3_learned_at_both_thresholds(m, expected):
    assert ledger.learned_verdict(m) is expected


@pytest.mark.parametrize(
    "goal, low, expected",
    [
        (ledger.WORKING_GOAL, ledger.WORKING_LOW, C),
        (np.mean([0.7, 0.9]), ledger.WORKING_LOW, C),
        (ledger.WORKING_GOAL - 0.01, 0.75, P),  # the rate misses, the bound does not
        (0.9, ledger.WORKING_LOW - 0.01, P),  # the bound misses
        (ledger.LEARNED, 0.45, P),
        (ledger.LEARNED - 0.01, 0.45, R),
    ],
)
def test_c2b_working_agent_at_issue_19s_target(goal, low, expected):
    assert ledger.working_verdict((goal, low, 0.95, 3, 600, 0.05, 0.89)) is expected


@pytest.mark.parametrize(
    "m, expected",
    [
        ((0.01, 0.5, 0.1, 0.1), C),  # as many time-outs counts
        ((0.01, 0.5, 0.2, 0.1), P),
        ((0.5, 0.5, 0.0, 0.1), P),  # as many slow steps does not
        ((0.6, 0.5, 0.2, 0.1), R),
    ],
)
def test_c4_slow_steps_and_time_outs(m, expected):
    assert ledger.c4_verdict((*m, 0.02)) is expected


@pytest.mark.parametrize(
    "m, expected",
    [
        ((ledger.EPSILON_END - 1e-3, 0.3, 0.3), C),
        ((ledger.EPSILON_END, 0.3, 0.1), P),
        ((ledger.EPSILON_END, 0.3, 0.3), R),
    ],
)
def test_c5_epsilon_at_the_end(m, expected):
    assert ledger.c5_verdict(m) is expected


@pytest.mark.parametrize(
    "m, expected",
    [
        ((ledger.C6_KEEP * 0.3, 0.1, 0.3), C),  # exactly half of E0 kept
        ((0.14, 0.1, 0.3), P),  # beats raw d, keeps less than half
        ((0.2, 0.2, 0.3), P),  # keeps enough, only ties raw d
        ((0.0, 0.0, 0.0), R),  # an E0 success of 0 keeps nothing
        ((0.1, 0.2, 0.3), R),
    ],
)
def test_c6_reciprocal_distance_in_bigger_worlds(m, expected):
    assert ledger.c6_verdict(m) is expected


@pytest.mark.parametrize(
    "m, expected",
    [
        ((np.nan, 0.5, 1.2, 0.4), N),
        ((1.2, 0.5, np.nan, 0.4), N),
        ((1.2, 0.5, 1.2, 0.5), C),  # ties count for eq. 5.3
        ((1.2, 0.4, 1.3, 0.5), P),
        ((1.4, 0.6, 1.3, 0.5), P),
        ((1.4, 0.4, 1.3, 0.5), R),
    ],
)
def test_c7_shaping_paths_and_clearance(m, expected):
    assert ledger.c7_verdict(m) is expected


@pytest.mark.parametrize(
    "verdict, m, expected",
    [
        # C8: (clearance product, ratio, collisions product, ratio); ties count against the claim
        (ledger.c8_verdict, (0.4, 0.5, 0.3, 0.2), C),
        (ledger.c8_verdict, (0.5, 0.5, 0.3, 0.2), P),
        (ledger.c8_verdict, (0.4, 0.5, 0.2, 0.2), P),
        (ledger.c8_verdict, (0.6, 0.5, 0.1, 0.2), R),
        # C9: (min clearance sensor rule, contact rule, E1 contacts sensor rule, contact rule)
        (ledger.c9_verdict, (0.9, 0.4, 0.1, 0.3), C),
        (ledger.c9_verdict, (0.4, 0.4, 0.1, 0.3), P),
        (ledger.c9_verdict, (0.9, 0.4, 0.3, 0.3), P),
        (ledger.c9_verdict, (0.3, 0.4, 0.4, 0.3), R),
        # C10: (laser, depth) unsensed-contact shares
        (ledger.c10_verdict, (0.0, 0.02), C),
        (ledger.c10_verdict, (0.02, 0.02), P),
        (ledger.c10_verdict, (0.03, 0.01), P),
        (ledger.c10_verdict, (0.0, 0.0), R),
    ],
)
def test_c8_c9_c10_compare_without_a_margin(verdict, m, expected):
    assert verdict(m) is expected


@pytest.mark.parametrize(
    "m, expected",
    [
        ((0.0, 0.5, 0.5, 0.5), N),
        ((0.3, 0.0, 0.0, ledger.C11_KEEP * 0.3), C),  # 0.24: at the threshold
        ((0.3, 0.0, 0.0, 0.239), P),
        ((0.3, 0.0, 0.0, ledger.C11_PARTLY * 0.3), P),
        ((0.3, 0.0, 0.0, 0.149), R),
    ],
)
def test_c11_transfer_keeps_a_share_of_e0(m, expected):
    assert ledger.c11_verdict(m) is expected


GOOD_C12 = {
    "parity_max": 2e-6,
    "parity_target": 1e-5,
    "noise_floor": 1e-6,
    "success_change_fp16": 0.0,
    "p99_max_ms": 1.0,
    "control_period_ms": 200.0,
}


@pytest.mark.parametrize(
    "change, expected",
    [
        ({"parity_max": 3e-5, "noise_floor": 1.5e-5}, C),  # above the target, at twice the float32 floor
        ({"parity_max": 3.1e-5, "noise_floor": 1.5e-5}, P),
        ({"parity_max": 1e-5}, P),  # at the target: not below it, and above twice the floor
        ({"success_change_fp16": 0.55 - 0.5}, C),  # five points, float-rounded above 0.05
        ({"success_change_fp16": -ledger.C12_FP16_CHANGE}, C),
        ({"success_change_fp16": -0.06}, P),
        ({"p99_max_ms": ledger.C12_LATENCY_SHARE * 200.0}, C),
        ({"p99_max_ms": 20.1}, P),
        ({"parity_max": 1e-3, "p99_max_ms": 20.1}, P),
        ({}, C),
        ({"parity_max": 1e-3, "success_change_fp16": 0.2, "p99_max_ms": 50}, R),
    ],
)
def test_c12_parity_fp16_and_latency_thresholds(change, expected):
    assert ledger.c12_verdict({**GOOD_C12, **change}) is expected


@pytest.mark.parametrize(
    "m, expected",
    [
        ((0.4, 0.4, 1.5, 1.5), C),  # ties count for continuous control
        ((0.4, 0.4, 1.6, 1.5), P),
        ((0.4, 0.6, 1.2, 1.5), P),
        ((0.4, 0.4, 1.2, np.nan), R),  # without a path ratio only more goals confirm
        ((0.0, 0.2, np.nan, 1.5), R),
    ],
)
def test_c14_ties_and_missing_paths(m, expected):
    assert ledger.c14_verdict(m) is expected


def test_c13_c15_touching_intervals_cannot_tell():
    assert ledger.separated_verdict(((0.3, 0.2, 0.4), (0.1, 0.05, 0.2))) is N
    assert ledger.separated_verdict(((0.3, 0.21, 0.4), (0.1, 0.05, 0.2))) is C
    assert ledger.separated_verdict(((0.1, 0.05, 0.19), (0.3, 0.2, 0.4))) is R


def test_each_tolerance_states_the_thresholds_its_predicate_uses():
    assert f"{ledger.C1_TOTALS[0]:,} / {ledger.C1_TOTALS[1]:,}" in ledger.C1_TOLERANCE
    laser = ledger.learned_tolerance("laser agent")
    assert (
        "laser agent" in laser and ">= 50%" in laser and "10 points or more" in laser and "a choice" in laser
    )
    assert ">= 80%" in ledger.C2B_TOLERANCE and ">= 70%" in ledger.C2B_TOLERANCE
    assert "issue 19" in ledger.C2B_TOLERANCE
    assert "below 0.05 m/s" in ledger.C4_TOLERANCE
    assert "< 0.05" in ledger.C5_TOLERANCE
    assert ">= 50% of" in ledger.C6_TOLERANCE
    assert ">= 80% of" in ledger.C11_TOLERANCE and "partly at >= 50%" in ledger.C11_TOLERANCE
    c12 = ledger.c12_tolerance(GOOD_C12)
    assert "< 1e-5" in c12 and "2 x" in c12 and "noise floor" in c12
    assert "<= 5 points" in c12 and "10% of the 200 ms" in c12
    assert "disjoint 95% intervals" in ledger.separated_tolerance("a", "b")
    for text in (ledger.C4_TOLERANCE, ledger.C7_TOLERANCE, ledger.C8_TOLERANCE, ledger.C14_TOLERANCE):
        assert text.startswith(ledger.NO_MARGIN) and "partly" in text
    assert "not testable" in ledger.C7_TOLERANCE and "not testable" in ledger.C14_TOLERANCE


def test_a_claim_whose_ablation_is_not_run_says_why_in_its_tolerance():
    record = ledger.not_run_record(
        ("fixed layout",),
        "book",
        id="C13",
        statement="s",
        source="thesis 001 sec. 5.2.3",
        thesis_value=None,
        tolerance=ledger.separated_tolerance("random layouts", "one fixed layout"),
        measured=lambda: pytest.fail("a claim that was not run measures nothing"),
        predicate=ledger.separated_verdict,
        fmt=str,
    )
    assert record.verdict is N and record.measured == "not run under the book profile"
    assert record.tolerance.startswith("not testable under the book profile")
    assert "(fixed layout)" in record.tolerance and "all_ablations" in record.tolerance
    assert record.tolerance.endswith(ledger.separated_tolerance("random layouts", "one fixed layout"))


def test_every_row_of_the_ledger_declares_a_tolerance_and_a_named_predicate():
    tree = ast.parse(inspect.getsource(ledger.claims))
    calls = [
        node
        for node in ast.walk(tree)
        if isinstance(node, ast.Call)
        and isinstance(node.func, ast.Name)
        and node.func.id in ("judge", "if_run")
    ]
    rows = [call for call in calls if any(k.arg == "id" for k in call.keywords)]
    ids = [ast.literal_eval(next(k.value for k in call.keywords if k.arg == "id")) for call in rows]
    assert sorted(ids) == sorted(["C1", "C2", "C2b", "C3b", "C6b", "C15b", *(f"C{i}" for i in range(3, 16))])
    for call in rows:
        keywords = {k.arg: k.value for k in call.keywords}
        assert "tolerance" in keywords, ast.unparse(keywords["id"])
        assert not isinstance(keywords["predicate"], ast.Lambda), ast.unparse(keywords["id"])


def test_c3b_depth_target_on_both_sides():
    m = lambda goal: (goal, goal - 0.05, goal + 0.05, 3, 600, 0.1, 0.65)  # noqa: E731
    assert ledger.depth_verdict(m(ledger.DEPTH_GOAL)) is Verdict.CONFIRMED
    assert ledger.depth_verdict(m(ledger.DEPTH_GOAL - 0.01)) is Verdict.PARTLY
    assert ledger.depth_verdict(m(ledger.LEARNED)) is Verdict.PARTLY
    assert ledger.depth_verdict(m(ledger.LEARNED - 0.01)) is Verdict.REFUTED
    assert f"{ledger.DEPTH_GOAL:.0%}" in ledger.C3B_TOLERANCE
