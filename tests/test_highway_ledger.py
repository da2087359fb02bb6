"""Part III's ledger without its runs: the sides of each threshold that
tests/test_highway_experiments.py leaves out, and the tolerance every row declares."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from thesis_lib.core.claims import Verdict
from thesis_lib.highway import ledger as hl


def test_every_judged_claim_declares_a_tolerance_written_from_its_thresholds():
    judged = {f"C{n}" for n in (*range(1, 9), *range(12, 17))}
    assert set(hl.TOLERANCES) == judged
    assert all(text.strip() for text in hl.TOLERANCES.values())
    t = hl.TOLERANCES
    assert f"{hl.C1_MARGIN_MPH:g} mph" in t["C1"] and f"{hl.C3_WITHIN_MPH:g} mph" in t["C3"]
    assert f"p < {hl.C5_ALPHA:g}" in t["C5"] and f"{hl.BOUND_TOLERANCE:g}" in t["C6"]
    assert f"{hl.C7_NOISE:g}" in t["C7"] and all(f in t["C7"] for f, ok in hl.CONVERGENT.items() if ok)
    assert all(f"{v:g}" in t["C8"] for v in (hl.C8_NOISE, hl.C8_DIVERGED, hl.C8_CONVERGED))
    assert f"{hl.C12_SUM:g}" in t["C12"] and f"{hl.C12_PREDICTION:g}" in t["C12"]
    assert all(f"{v:g}" in t["C14"] for v in (hl.C14_WITHIN, hl.C14_NOOP, hl.C14_DECELERATE))
    assert all(f"{v:g}" in t["C15"] for v in (*hl.C15_BAND, hl.C15_CEILING))
    assert f"{hl.C16_GAP:g}" in t["C16"]


def test_c3_below_the_random_policy():
    assert hl.c3_verdict((47.0, 50.0, 49.0)) and not hl.c3_verdict((46.9, 50.0, 49.0))


def test_c6_extra_trees_outside_the_bound():
    assert not hl.c6_verdict((False, 11.0, 10.0, True))


def test_c7_geometric_on_both_sides_of_its_slack():
    gamma = 0.9
    assert hl.c7_geometric(np.array([1.0, 0.9, 0.81]), gamma)
    assert hl.c7_geometric(np.array([1.0, 0.9 + hl.C7_NOISE / 2]), gamma)
    assert not hl.c7_geometric(np.array([1.0, 0.9 + 2 * hl.C7_NOISE]), gamma)
    assert not hl.c7_geometric(np.array([1.0, 0.5, 0.5]), gamma)  # a plateau


def test_c8_on_both_sides_of_its_noise_and_at_its_edges():
    gamma = 0.95
    assert hl.c8_verdict((gamma + hl.C8_NOISE / 2, 1e3, 1e-4, gamma))
    assert not hl.c8_verdict((gamma + 2 * hl.C8_NOISE, 1e3, 1e-4, gamma))
    assert not hl.c8_verdict((0.9, hl.C8_DIVERGED, 1e-4, gamma))  # strictly past it
    assert not hl.c8_verdict((0.9, 1e3, hl.C8_CONVERGED, gamma))  # strictly below it


def test_c12_at_its_floors():
    assert hl.c12_verdict((hl.C12_SUM, hl.C12_PREDICTION))


def test_c14_each_median_on_each_side():
    noop, dec, w = hl.C14_NOOP, hl.C14_DECELERATE, hl.C14_WITHIN
    assert hl.c14_verdict((noop - 0.9 * w, dec - 0.9 * w, True))
    assert not hl.c14_verdict((noop - 1.1 * w, dec, True))
    assert not hl.c14_verdict((noop, dec + 1.1 * w, True))
    assert not hl.c14_verdict((noop, dec - 1.1 * w, True))


def test_c15_band_edges_and_ceiling():
    low, high = hl.C15_BAND
    assert hl.c15_verdict((low, 70.0)) is Verdict.CONFIRMED
    assert hl.c15_verdict((high, 70.0)) is Verdict.CONFIRMED
    assert hl.c15_verdict((high + 0.1, 71.0)) is Verdict.PARTLY
    assert hl.c15_verdict((66.0, hl.C15_CEILING)) is Verdict.CONFIRMED  # at the ceiling is not above it


def test_c16_at_its_gap_and_with_the_kd_tree_disagreeing():
    agree = {"kd-tree": 1.0, "extra-trees": 1.0}
    assert hl.c16_verdict(SimpleNamespace(max_gap=hl.C16_GAP, agreement_untied=agree)) is Verdict.CONFIRMED
    assert hl.c16_verdict(SimpleNamespace(max_gap=2 * hl.C16_GAP, agreement_untied=agree)) is Verdict.REFUTED
    kd_off = {"kd-tree": 0.99, "extra-trees": 1.0}
    assert hl.c16_verdict(SimpleNamespace(max_gap=0.0, agreement_untied=kd_off)) is Verdict.REFUTED


def test_c3_is_not_testable_when_dqn_finished_no_episode():
    assert hl.c3_verdict((float("nan"), 47.0, 47.0)) is Verdict.NOT_TESTABLE
