"""Part II's claims ledger (thesis 001, spec sec. 9): every predicate on made-up measurements, on both
sides of each threshold, and every row's declared tolerance. Nothing here trains an agent."""

import ast
import inspect

import numpy as np
import pytest

from thesis_lib.core.claims import Verdict
from thesis_lib.core.stats import Interval
from thesis_lib.navigation import ledger

C, P, R, N = Verdict.CONFIRMED, Verdict.PARTLY, Verdict.REFUTED, Verdict.NOT_TESTABLE
I, U = Verdict.INCONCLUSIVE, Verdict.UNDERPOWERED


def interval(low, high, seeds=5):
    """A made-up interval over ``seeds`` seeds."""
    return Interval((low + high) / 2, low, high, "made up", seeds, 200, (0.5,) * seeds)


def comparison(low, high, seeds=5):
    """A made-up comparison whose difference has the interval (low, high)."""
    return ledger.Comparison(interval(0.0, 1.0, seeds), interval(0.0, 1.0, seeds), interval(low, high, seeds))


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
    "rate, gap, seeds, expected",
    [
        ((0.71, 0.9), (0.01, 0.1), 5, C),
        ((0.75, 0.85), (-0.12, -0.03), 5, P),  # the rate clears, the agent is below the controller
        ((0.6, 0.69), (-0.12, -0.03), 5, R),  # neither part holds
        ((0.6, 0.69), (0.01, 0.1), 5, P),  # above the controller, the rate wholly below 70%
        ((0.65, 0.9), (0.01, 0.1), 5, I),  # the rate straddles 70%
        ((0.71, 0.9), (-0.05, 0.1), 5, I),  # the gap straddles 0
        ((0.71, 0.9), (0.01, 0.1), 3, U),  # three seeds: no verdict
    ],
)
def test_c2b_working_agent_judged_as_the_page_states_it(rate, gap, seeds, expected):
    m = ledger.AgainstController(interval(*rate, seeds), interval(0.8, 0.9, 1), interval(*gap, seeds), 0.01)
    assert ledger.working_verdict(m) is expected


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
    "e4, keep, expected",
    [
        ((0.01, 0.2), (0.01, 0.1), C),
        ((0.01, 0.2), (-0.2, -0.1), P),
        ((-0.2, -0.01), (-0.2, -0.1), R),
        ((-0.01, 0.2), (0.01, 0.1), I),
    ],
)
def test_c6_reciprocal_distance_in_bigger_worlds(e4, keep, expected):
    assert ledger.c6_verdict(ledger.C6Measure(comparison(*e4), interval(*keep))) is expected
    one_seed = ledger.C6Measure(comparison(*e4, seeds=1), interval(*keep, seeds=1))
    assert ledger.c6_verdict(one_seed) in (U, R)


@pytest.mark.parametrize(
    "path, clearance, expected",
    [
        (None, (0.1, 0.2), N),  # a seed reached no goal: no path ratio
        ((-0.3, -0.1), (0.1, 0.2), C),  # shorter paths and more clearance under eq. 5.3
        ((-0.3, 0.1), (0.1, 0.2), I),  # the path ratios cannot be told apart
        ((0.1, 0.3), (0.1, 0.2), P),
        ((0.1, 0.3), (-0.2, -0.1), R),
    ],
)
def test_c7_shaping_paths_and_clearance(path, clearance, expected):
    m = ledger.C7Measure(None if path is None else comparison(*path), comparison(*clearance))
    assert ledger.c7_verdict(m) is expected
    if path is not None:
        few = ledger.C7Measure(comparison(*path, seeds=3), comparison(*clearance, seeds=3))
        assert ledger.c7_verdict(few) is U


@pytest.mark.parametrize(
    "clearance, contact, expected",
    [
        ((0.1, 0.5), (-0.2, -0.1), C),  # more clearance, fewer E1 contacts under the sensor rule
        ((-0.1, 0.5), (-0.2, -0.1), I),
        ((0.1, 0.5), (0.1, 0.2), P),
        ((-0.5, -0.1), (0.1, 0.2), R),
    ],
)
def test_c9_sensor_rule_is_safer_by_its_intervals(clearance, contact, expected):
    assert ledger.c9_verdict(ledger.C9Measure(comparison(*clearance), comparison(*contact))) is expected


def test_c10_counts_the_missed_contacts_and_compares_the_sensors_by_interval():
    rng = np.random.default_rng(0)
    laser = [rng.random(400) < 0.01 for _ in range(5)]
    depth = [rng.random(400) < 0.2 for _ in range(5)]
    m = ledger.c10_measure(laser, depth)
    assert m.seen == {"laser": int(np.sum(laser)), "depth": int(np.sum(depth))}
    assert m.share.difference.low > 0 and ledger.c10_verdict(m) is C
    assert (
        ledger.c10_verdict(ledger.c10_measure(depth, laser)) is P
    )  # seen, but the depth camera misses fewer
    none = [np.zeros(400, bool)] * 5
    assert ledger.c10_verdict(ledger.c10_measure(none, none)) is R
    assert ledger.c10_verdict(ledger.c10_measure(laser[:2], depth[:2])) is U


def test_c11_transfer_keeps_a_share_of_e0_over_seeds():
    e0 = np.array([0.8, 0.7, 0.9, 0.75, 0.85])

    def measure(e3):
        return ledger.c11_measure(
            {
                "laser": {"E0": e0, "E1": e0, "E2": e0, "E3": e3},
                "depth": {"E0": e0, "E1": e0, "E2": e0, "E3": e3},
            }
        )

    assert ledger.c11_verdict(measure(e0)) is C  # E3 keeps all of E0
    assert ledger.c11_verdict(measure(0.5 * e0)) is R
    assert ledger.c11_verdict(measure(ledger.C11_KEEP * e0 + np.array([0.1, -0.1, 0.05, -0.05, 0.0]))) is I
    m = measure(e0)
    assert m.success["E0"] == pytest.approx(e0.mean()) and m.keep.n_seeds == 5
    zero = np.zeros(5)
    m0 = ledger.c11_measure({"laser": dict.fromkeys(("E0", "E1", "E2", "E3"), zero)})
    assert ledger.c11_verdict(m0) is N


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
    "clearance, collision, expected",
    [
        ((-0.3, -0.1), (0.01, 0.1), C),
        ((-0.3, 0.1), (0.01, 0.1), I),
        ((0.1, 0.3), (0.01, 0.1), P),
        ((0.1, 0.3), (-0.1, -0.01), R),
    ],
)
def test_c8_product_reading_lowers_clearance_and_raises_collisions(clearance, collision, expected):
    assert ledger.c8_verdict(ledger.C8Measure(comparison(*clearance), comparison(*collision))) is expected


@pytest.mark.parametrize(
    "success, path, expected",
    [
        ((0.01, 0.2), (-0.3, -0.1), C),
        ((0.01, 0.2), (0.1, 0.3), P),
        ((0.01, 0.2), None, C),  # without a path ratio, success alone
        ((-0.2, -0.01), None, R),
        ((-0.1, 0.2), (-0.3, -0.1), I),
    ],
)
def test_c14_success_and_paths_by_interval(success, path, expected):
    m = ledger.C14Measure(comparison(*success), None if path is None else comparison(*path))
    assert ledger.c14_verdict(m) is expected


def test_c13_c15_a_difference_straddling_zero_is_inconclusive():
    assert ledger.comparison_verdict(comparison(-0.01, 0.2)) is I
    assert ledger.comparison_verdict(comparison(0.01, 0.2)) is C
    assert ledger.comparison_verdict(comparison(-0.2, -0.01)) is R
    assert ledger.comparison_verdict(comparison(0.01, 0.2, seeds=1)) is U
    assert "cannot tell them apart" in ledger.comparison_text(comparison(-0.01, 0.2))


def test_each_tolerance_states_the_thresholds_its_predicate_uses():
    assert f"{ledger.C1_TOTALS[0]:,} / {ledger.C1_TOTALS[1]:,}" in ledger.C1_TOLERANCE
    laser = ledger.learned_tolerance("laser agent")
    assert (
        "laser agent" in laser and ">= 50%" in laser and "10 points or more" in laser and "a choice" in laser
    )
    assert "above 70%" in ledger.C2B_TOLERANCE and "controller" in ledger.C2B_TOLERANCE
    assert "underpowered on fewer than 5 seeds" in ledger.C2B_TOLERANCE
    assert "below 0.05 m/s" in ledger.C4_TOLERANCE
    assert "< 0.05" in ledger.C5_TOLERANCE
    assert ">= 50% of" in ledger.C6_TOLERANCE
    assert ">= 80% of" in ledger.C11_TOLERANCE and "t interval over seeds" in ledger.C11_TOLERANCE
    c12 = ledger.c12_tolerance(GOOD_C12)
    assert "< 1e-5" in c12 and "2 x" in c12 and "noise floor" in c12
    assert "<= 5 points" in c12 and "10% of the 200 ms" in c12
    assert "wholly above 0" in ledger.separated_tolerance("a", "b")
    assert ledger.C4_TOLERANCE.startswith(ledger.NO_MARGIN) and "partly" in ledger.C4_TOLERANCE
    for text in (
        ledger.C6_TOLERANCE,
        ledger.C7_TOLERANCE,
        ledger.C8_TOLERANCE,
        ledger.C9_TOLERANCE,
        ledger.C10_TOLERANCE,
        ledger.C11_TOLERANCE,
        ledger.C14_TOLERANCE,
    ):
        assert "interval" in text and "underpowered on fewer than 5 seeds" in text
    assert "not testable" in ledger.C7_TOLERANCE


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
        predicate=ledger.comparison_verdict,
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
    target = ledger.DEPTH_GOAL
    m = lambda low, high, seeds=5: ledger.AgainstController(  # noqa: E731
        interval(low, high, seeds), interval(0.6, 0.7, 1), interval(-0.1, 0.1, seeds), 0.1
    )
    assert ledger.depth_verdict(m(target + 0.01, target + 0.2)) is C
    assert ledger.depth_verdict(m(target - 0.01, target + 0.2)) is I
    assert ledger.depth_verdict(m(target - 0.2, target - 0.01)) is R
    assert ledger.depth_verdict(m(target + 0.01, target + 0.2, seeds=3)) is U
    assert f"{ledger.DEPTH_GOAL:.0%}" in ledger.C3B_TOLERANCE


def test_an_underpowered_comparison_says_how_many_seeds_a_verdict_would_need():
    from thesis_lib.core.stats import seeds_needed

    a, b = np.array([0.5, 0.7, 0.6]), np.array([0.4, 0.5, 0.45])
    m = ledger.seed_comparison(a, b)
    expected = seeds_needed(a.mean() - b.mean(), np.sqrt((a.var(ddof=1) + b.var(ddof=1)) / 2), groups=2)
    assert f"about {expected} seeds would tell a difference of +15% from 0" in ledger.comparison_text(m)
    assert "no spread between seeds" in ledger.needs(ledger.seed_comparison([0.5], [0.4]))
    five = ledger.seed_comparison(np.linspace(0.5, 0.7, 5), np.linspace(0.4, 0.5, 5))
    assert ledger.needs(five) == "" and "underpowered" not in ledger.comparison_text(five)
