"""Part I experiments (thesis 000 ch. 6): runs, figures, claims, on small budgets."""

import dataclasses
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import numpy as np
import pytest

from thesis_lib import book
from thesis_lib.pvf import experiments as pvf
from thesis_lib.pvf import ledger

ROOT = Path(__file__).resolve().parents[1]


def small(id: str, episodes: int = 40) -> pvf.Experiment:
    return dataclasses.replace(pvf.EXPERIMENTS[id], episodes=episodes)


def test_transfer_run_is_deterministic_and_shaped():
    exp = small("gamma-0.10-k3")
    first, second = pvf.transfer_run(exp, 3), pvf.transfer_run(exp, 3)
    np.testing.assert_array_equal(first.targets[0].curve, second.targets[0].curve)
    np.testing.assert_array_equal(first.pvfs, second.pvfs)
    run = first.targets[0]
    assert run.curve.shape == (exp.lspi.max_iter,)
    assert np.all((run.curve >= 0) & (run.curve <= 1))
    assert first.pvfs.shape == (330 * 4, 3)
    assert first.n_source_samples == 40 * 150
    assert run.n_samples < first.n_source_samples  # transitions leaving the goal are dropped


def test_transfer_uses_fresh_target_samples_and_target_optimum():
    exp = small("goal-policy-0.30")
    run = pvf.transfer_run(exp, 1).targets[0]
    assert run.goal == (8, 27)
    assert run.optimum == pytest.approx(
        pvf.optimal_performance(pvf.EXPERIMENTS["goal-policy-0.30"].targets[0])
    )
    assert not exp.same_task and pvf.EXPERIMENTS["distance"].same_task


def test_optimal_values_match_the_thesis_within_the_specs_tolerance_not_its_printed_precision():
    table = pvf.optima_table()
    gaps = [abs(o - t) for o, t in zip(table.ours, table.thesis)]
    assert max(gaps) <= ledger.C1_TOLERANCE  # the spec's tolerance, a choice (the metric is reconstructed)
    assert max(gaps) > ledger.PRINTED_PRECISION  # the thesis's three decimals are not reproduced exactly
    assert table.ours[0] == pytest.approx(table.ours[1], abs=1e-12)  # the mirror goals of setting 1


def test_c1_verdict_on_both_sides_of_its_tolerance():
    assert ledger.c1_verdict((0.0049, 0.001, 0, 5)) is True
    assert ledger.c1_verdict((0.0051, 0.001, 0, 5)) is False
    assert ledger.c1_verdict((0.001, 0.0051, 5, 5)) is False


def test_experiment_scaling_and_errors():
    assert pvf.experiment("tilt-against", "thesis").episodes == 150_000
    assert pvf.experiment("tilt-against", "smoke").episodes == 15_000
    with pytest.raises(ValueError, match="unknown experiment"):
        pvf.experiment("nope")


def outcome(
    ratio: float, converged: bool, cycle: int = 0, optimum: float = 0.1, seeds: int = 4
) -> pvf.Outcome:
    n = seeds
    return pvf.Outcome(np.full(n, converged), np.full(n, ratio * optimum), np.full(n, cycle), optimum)


def test_claim_predicates_follow_the_outcomes():
    predicates = pvf.claim_predicates()
    perfect = lambda id, target: outcome(1.0, True)  # noqa: E731
    broken = lambda id, target: outcome(0.1, False, cycle=2)  # noqa: E731
    assert predicates["C12"](perfect) and not predicates["C12"](broken)
    assert predicates["C19"](perfect) and not predicates["C20"](perfect)  # C20 wants a poor solution
    assert not predicates["C15"](perfect) and predicates["C14"](broken) is False  # worse-than needs contrast

    def graded(id, target):  # C21: performance rising as epsilon falls
        return outcome({"tilt-against-0.75": 0.5, "tilt-against-0.50": 0.7}.get(id, 0.95), True)

    assert predicates["C21"](graded)


def test_every_figure_is_drawn_in_its_notebook():
    ids = [fid for fid in book.figure_ids() if fid.startswith("pvf/")]
    assert {"pvf/fig-6.1", "pvf/fig-6.28", "pvf/fig-6.47", "pvf/fig-3.1"} <= set(ids)
    thesis_results = {f"pvf/fig-6.{n}" for n in [*range(2, 18), *range(21, 36), *range(37, 48)]}
    assert thesis_results <= set(ids), sorted(thesis_results - set(ids))
    for fid in ids:
        notebook = (ROOT / book.declared(fid).notebook).read_text()
        assert f'"{fid}"' in notebook, f"{fid} is not drawn in {book.declared(fid).notebook}"


def test_maps_and_values_draw():
    for fid in ("pvf/fig-6.1", "pvf/fig-6.36", "pvf/fig-6.2", "pvf/fig-3.1"):
        fig = book.draw(fid)
        assert fig.axes
    assert pvf.chain_figure().max_error < 1e-10


def test_structural_claims_on_small_problems():
    checks = pvf.structural_checks("smoke")
    assert checks.p_vs_laplacian < 1e-8 and checks.epsilon_independence < 1e-10 and checks.petrik < 1e-10
    assert 0.0 <= checks.directed_subspace <= 1.0


def test_pvf_predicates_c2_to_c4_and_c22_to_c25_on_both_sides():
    from thesis_lib.core.claims import Verdict

    assert ledger.c2_verdict(((0.3, 0.1), (0.1, 0.2, 0.3))) is Verdict.CONFIRMED
    assert ledger.c2_verdict(((0.2, 0.1), (0.1, 0.2, 0.3))) is Verdict.PARTLY  # exactly twice: not more
    assert ledger.c2_verdict(((0.2, 0.1), (0.3, 0.2, 0.3))) is Verdict.REFUTED
    stuck, converged = outcome(0.4, False, seeds=10), outcome(1.0, True, seeds=10)
    assert ledger.c3_verdict((stuck, 0.49)) is Verdict.CONFIRMED
    assert ledger.c3_verdict((stuck, 0.5)) is Verdict.PARTLY
    assert ledger.c3_verdict((converged, 0.5)) is Verdict.REFUTED
    assert ledger.c4_verdict(stuck) is Verdict.CONFIRMED and ledger.c4_verdict(converged) is Verdict.REFUTED
    for verdict, tolerance in (
        (ledger.c22_verdict, ledger.C22_TOLERANCE),
        (ledger.c23_verdict, ledger.C23_TOLERANCE),
        (ledger.c24_verdict, ledger.C24_SINE),
        (ledger.c25_verdict, ledger.C25_TOLERANCE),
    ):
        assert verdict(0.5 * tolerance) and not verdict(tolerance) and not verdict(2 * tolerance)
