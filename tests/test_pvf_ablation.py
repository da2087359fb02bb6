"""The ablation of Part I over the thesis's unstated choices (spec sec. 8.2): seeding, variants, jobs,
the claim matrix and its figures."""

from __future__ import annotations

import dataclasses

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from thesis_lib.core.profiles import budget
from thesis_lib.pvf import ablation as pvf_ablation
from thesis_lib.pvf import experiments as pvf
from thesis_lib.pvf import graphs
from thesis_lib.pvf import plots as plotting_pvf
from thesis_lib.pvf.basis import extract_pvfs, pvfs_from_graph
from thesis_lib.pvf.domain import random_walk, three_rooms
from thesis_lib.pvf.experiments import EXPERIMENTS, TargetRun

SEED = 11


@pytest.fixture(scope="module")
def small():
    """A smoke-sized experiment (50 episodes x 150 steps, k = 3), its headline run and its ablation run."""
    exp = dataclasses.replace(EXPERIMENTS["gamma-0.10-k3"], episodes=50)
    job = pvf_ablation.AblationJob(exp, "ordinary", False)
    return exp, pvf.transfer_run(exp, SEED), pvf_ablation.ablation_run(job, SEED)


def test_headline_variant_reproduces_the_headline_run_bit_for_bit(small):
    _, headline, ablation = small
    assert np.array_equal(ablation.eigenvalues["L"], headline.eigenvalues)
    assert ablation.n_source_samples == headline.n_source_samples
    assert len(ablation.targets["L"]) == len(headline.targets) == 1
    for ours, theirs in zip(ablation.targets["L"], headline.targets):
        for f in dataclasses.fields(TargetRun):
            a, b = getattr(ours, f.name), getattr(theirs, f.name)
            assert np.array_equal(a, b), f.name


def test_chung_and_sum_differ_from_the_literal_variant(small):
    _, _, ablation = small
    assert set(ablation.targets) == {"L", "Chung", "Sum"}
    for other in ("Chung", "Sum"):
        assert not np.allclose(ablation.eigenvalues[other], ablation.eigenvalues["L"])
    assert any(
        not np.array_equal(c.curve, l.curve) or not np.array_equal(c.values, l.values)
        for c, l in zip(ablation.targets["Chung"], ablation.targets["L"])
    )


def test_variant_configs():
    exp = EXPERIMENTS["tilt-against-0.10"]
    literal = pvf_ablation.AblationJob(exp, "absorbing", True)
    assert literal.graph.horizon == exp.steps == 1 and literal.graph.symmetrize == "none"
    assert literal.graph.goal_in_model == "absorbing"
    assert pvf_ablation.AblationJob(exp).graph.horizon == 150
    assert literal.pvf_config("Chung").operator == "directed_normalized"
    assert literal.pvf_config("Chung").graph.symmetrize == "none"
    undirected = pvf_ablation.AblationJob(EXPERIMENTS["gamma-0.10"])
    assert undirected.pvf_config("L").operator == undirected.pvf_config("Sum").operator == "normalized"
    assert undirected.pvf_config("L").graph == dataclasses.replace(EXPERIMENTS["gamma-0.10"].pvf.graph)
    assert undirected.pvf_config("Sum").graph.symmetrize == "sum"
    with pytest.raises(ValueError, match="model graph"):
        pvf_ablation.AblationJob(EXPERIMENTS["distance"])
    with pytest.raises(ValueError, match="goal_in_model"):
        pvf_ablation.AblationJob(exp, "restart")
    with pytest.raises(ValueError, match="only tilt"):
        pvf_ablation.job("gamma-0.10", literal_horizon=True)


def test_jobs_cover_the_grid_and_the_literal_horizon_only_for_tilt_experiments():
    jobs = pvf_ablation.ablation_jobs("smoke")
    seeds = pvf_ablation.ablation_seeds("smoke")
    assert seeds == pvf.seeds("smoke")[:1]
    ids = {j.experiment.id for j, _ in jobs}
    assert ids == {id for id, e in EXPERIMENTS.items() if e.pvf.graph.graph == "model"}
    assert "distance" not in ids and "random-walk" not in ids
    literal = {j.experiment.id for j, _ in jobs if j.literal_horizon}
    assert literal and all(id.startswith("tilt-") for id in literal)
    assert literal == {id for id in ids if id.startswith("tilt-")}
    for id in ids:
        n = sum(1 for j, _ in jobs if j.experiment.id == id)
        assert n == len(seeds) * (4 if id.startswith("tilt-") else 2), id
    assert all(
        j.experiment == pvf.experiment(j.experiment.id, "smoke") for j, _ in jobs
    )  # the profile's samples
    for profile in ("book", "thesis"):  # the first seeds of the Part, as many as the profile says
        n = budget("pvf", profile)["ablation_seeds"]
        assert pvf_ablation.ablation_seeds(profile) == pvf.seeds(profile)[:n] and len(pvf.seeds(profile)) >= n
    assert budget("pvf", "thesis")["ablation_seeds"] >= 10  # spec sec. 8.2


def test_pvfs_from_graph_equals_extract_pvfs():
    exp = dataclasses.replace(EXPERIMENTS["goal-domain"], episodes=20)
    source = three_rooms(exp.source)
    samples = random_walk(source, exp.episodes, exp.steps, 3)
    task = dict(
        n_states=source.n_states,
        n_actions=source.n_actions,
        s=samples.s,
        a=samples.a,
        s_next=samples.s_next,
        r=samples.r,
        goal=source.goal_state,
        cells=source.cells,
    )
    # state nodes keep it fast (330 nodes) and take the block-basis path; Chung's directed operator
    config = dataclasses.replace(
        exp.pvf, k=4, graph=dataclasses.replace(exp.pvf.graph, nodes="state", symmetrize="none")
    )
    whole = extract_pvfs(config, **task)
    parts = pvfs_from_graph(graphs.build_graph(config.graph, **task), config, source.n_actions)
    assert np.array_equal(whole.features, parts.features) and np.array_equal(
        whole.eigenvalues, parts.eigenvalues
    )


# --- the claim matrix, on synthetic runs ---------------------------------------------------------


def _target(goal, final: float, converged: bool) -> TargetRun:
    curve = np.full(16, final)
    return TargetRun(
        goal=goal,
        curve=curve,
        converged_at=5 if converged else 0,
        cycle=0,
        values=np.zeros(3),
        previous=np.zeros(3),
        optimum=0.1,
        discounted_return=0.0,
        n_samples=1,
    )


def _fake_runs(job, profile=None):
    """Synthetic ablation runs: performance 0.095 under L, 0.02 under Chung, 0.05 under Sum; the
    literal horizon halves it; an absorbing goal never converges."""
    levels = {"L": 0.095, "Chung": 0.02, "Sum": 0.05}
    factor = 0.5 if job.literal_horizon else 1.0
    conv = job.goal_in_model == "ordinary"
    return [
        pvf_ablation.AblationRun(
            1,
            {},
            {
                name: tuple(_target(t.goal, level * factor, conv) for t in job.experiment.targets)
                for name, level in levels.items()
            },
        )
        for _ in pvf_ablation.ablation_seeds(profile)
    ]


def _fake_headline(id, profile=None):
    return [pvf.TransferRun(np.zeros(1), np.zeros((1, 1)), 1, (_target((11, 30), 0.01, False),))]


STAND_IN = {
    "C9": lambda get: bool(get("gamma-0.10", 0).ratio.mean() >= 0.9),
    "C5": lambda get: bool(get("sa-domain", 0).final.mean() > get("distance", 0).final.mean()),
    "C19": lambda get: bool(
        get("tilt-towards", 0).converged.mean() >= 0.5 and get("tilt-towards", 0).ratio.mean() >= 0.9
    ),
    "C16": lambda get: bool(np.mean([get("goal-domain-1n", t).ratio.mean() for t in range(9)]) < 0.5),
}


def test_claim_matrix_assembles_outcomes_per_variant(monkeypatch):
    monkeypatch.setattr(pvf_ablation, "ablation_runs", _fake_runs)
    monkeypatch.setattr(pvf_ablation, "_headline_runs", _fake_headline)
    m = pvf_ablation.claim_matrix("smoke", STAND_IN)
    assert m.claims == ["C5", "C9", "C16", "C19"]  # the ledger's order, only the claims given
    assert m.variants[0] == m.headline == "L/ordinary/150" and len(m.variants) == 12
    col = {v: j for j, v in enumerate(m.variants)}
    row = {c: i for i, c in enumerate(m.claims)}
    assert (
        m.holds[row["C9"], col["L/ordinary/150"]] == 1 and m.holds[row["C9"], col["Chung/ordinary/150"]] == 0
    )
    assert np.isnan(m.holds[row["C9"], col["L/ordinary/literal"]])  # no tilt-* experiment in C9
    assert m.holds[row["C19"], col["L/ordinary/150"]] == 1
    assert m.holds[row["C19"], col["L/ordinary/literal"]] == 0  # halved performance
    assert m.holds[row["C19"], col["L/absorbing/150"]] == 0  # never converged
    assert m.holds[row["C5"], col["Chung/ordinary/150"]] == 1  # 0.02 > the headline distance graph's 0.01
    assert m.holds[row["C16"], col["Chung/absorbing/150"]] == 1
    assert m.main_ratio[row["C9"], col["Sum/ordinary/150"]] == pytest.approx(0.5)
    assert m.main[row["C16"]] == "goal-domain-1n (mean of 9)"
    r = m.rows.index("tilt-against")
    assert m.ratio[r, col["L/ordinary/literal"]] == pytest.approx(0.475)
    assert m.converged[r, col["L/absorbing/150"]] == 0 and m.converged[r, col["L/ordinary/150"]] == 1
    assert np.isnan(m.ratio[m.rows.index("gamma-0.10"), col["Sum/absorbing/literal"]])
    assert m.holds_under("C19") == ["L/ordinary/150"]
    text = m.describe()
    assert "C19 (holds in the headline): holds under 1/12 variants: L/ordinary/150" in text
    assert "C9 (holds in the headline): holds under 2/6" in text
    for plot in (plotting_pvf.plot_ablation_claims, plotting_pvf.plot_ablation_performance):
        fig = plot(m)
        fig.canvas.draw()
        plt.close(fig)


def test_claim_matrix_runs_the_ledgers_predicates(monkeypatch):
    if not hasattr(pvf, "claim_predicates"):
        pytest.skip("the ledger's predicates are not in experiments/pvf.py yet")
    monkeypatch.setattr(pvf_ablation, "ablation_runs", _fake_runs)
    monkeypatch.setattr(
        pvf_ablation,
        "_headline_runs",
        lambda id, profile=None: [
            pvf.TransferRun(
                np.zeros(1),
                np.zeros((1, 1)),
                1,
                tuple(_target(t.goal, 0.01, False) for t in EXPERIMENTS[id].targets),
            )
        ],
    )
    m = pvf_ablation.claim_matrix("smoke")
    assert m.claims == list(pvf_ablation.CLAIMS)
    assert set(np.unique(m.holds[~np.isnan(m.holds)])) <= {0.0, 1.0}
    assert all(
        p for i, c in enumerate(m.claims) for j, p in enumerate(m.parts[i]) if not np.isnan(m.holds[i, j])
    )


def _runs_one_seed_low(job, profile=None):
    """Synthetic ablation runs whose first seed alone is poor under L (0.02 against 0.1 for the others)."""
    levels = lambda k: {"L": 0.02 if k == 0 else 0.1, "Chung": 0.02, "Sum": 0.1}  # noqa: E731
    return [
        pvf_ablation.AblationRun(
            1,
            {},
            {
                name: tuple(_target(t.goal, level, True) for t in job.experiment.targets)
                for name, level in levels(k).items()
            },
        )
        for k, _ in enumerate(pvf_ablation.ablation_seeds(profile))
    ]


def test_seed_check_compares_with_every_seed_and_leaves_one_out(monkeypatch):
    monkeypatch.setattr(pvf_ablation, "ablation_runs", _runs_one_seed_low)
    monkeypatch.setattr(
        pvf,
        "runs",
        lambda id, profile=None: [
            pvf.TransferRun(np.zeros(1), np.zeros((1, 1)), 1, (_target((11, 30), 0.1, True),))
            for _ in pvf.seeds(profile)
        ],
    )
    check = pvf_ablation.seed_check("book", {"C9": STAND_IN["C9"]})
    assert (check.seeds, check.part_seeds) == (5, 10) and check.claims == ["C9"]
    # the headline variant: mean 0.084 / 0.1 on the five ablation seeds fails, 1.0 on all ten holds
    assert check.holds[0].tolist() == [0.0, 1.0] and check.changed() == ["C9"]
    assert check.main_ratio[0] == pytest.approx([0.84, 1.0]) and check.main_converged[0].tolist() == [
        1.0,
        1.0,
    ]
    col = {v: j for j, v in enumerate(check.variants)}
    # leaving out the poor seed (one of five) flips L's verdict; Chung and Sum are the same on every seed
    assert check.kept[0, col["L/ordinary/150"]] == pytest.approx(0.8)
    assert check.kept[0, col["Chung/ordinary/150"]] == check.kept[0, col["Sum/absorbing/150"]] == 1.0
    assert np.isnan(check.kept[0, col["L/ordinary/literal"]])  # C9 has no tilt-* experiment
    assert check.fragile() == [("C9", "L/ordinary/150"), ("C9", "L/absorbing/150")]
    fig = plotting_pvf.plot_ablation_seeds(check)
    fig.canvas.draw()
    plt.close(fig)
    one = pvf_ablation.seed_check("smoke", {"C9": STAND_IN["C9"]})  # a single ablation seed: no leave-one-out
    assert one.seeds == 1 and np.isnan(one.kept).all() and one.fragile() == []


def test_figures_are_registered_for_the_notebook():
    from thesis_lib import book

    for id in ("pvf/ablation", "pvf/ablation-performance", "pvf/ablation-seeds"):
        assert book.declared(id).notebook == pvf_ablation.NOTEBOOK
        assert book.figure(id).compute in (pvf_ablation.claim_matrix, pvf_ablation.seed_check)
