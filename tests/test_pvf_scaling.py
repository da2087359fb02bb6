"""Part I beyond the thesis: the sparse grid graph, the eigensolvers' agreement, the larger domain."""

import dataclasses

import matplotlib

matplotlib.use("Agg")
import numpy as np
import pytest

from thesis_lib import book
from thesis_lib.core import profiles
from thesis_lib.pvf import experiments as pvf
from thesis_lib.pvf import scaling as pvf_scaling
from thesis_lib.pvf.domain import RoomsConfig, three_rooms
from thesis_lib.pvf.laplacians import normalized_laplacian


def dense_adjacency(config: RoomsConfig) -> np.ndarray:
    """The grid's own graph from the dense model: an edge wherever some action moves between two cells."""
    W = (three_rooms(config).dynamics > 0).any(axis=1).astype(float)
    np.fill_diagonal(W, 0.0)
    return W


@pytest.mark.parametrize(
    "config",
    [
        RoomsConfig(),  # the thesis's 11 x 30 domain
        RoomsConfig(n_cols=50, goal=(11, 50)),
        RoomsConfig(n_rows=7, n_cols=24, room_width=6, door_rows=(2, 7), goal=(1, 1)),
    ],
)
def test_sparse_grid_graph_equals_the_dense_model(config):
    domain = three_rooms(config)
    np.testing.assert_array_equal(pvf_scaling.grid_blocked(config), domain.blocked)
    W = pvf_scaling.grid_adjacency(config)
    np.testing.assert_array_equal(W.toarray(), dense_adjacency(config))
    assert W.nnz == 2 * (
        config.n_rows * (config.n_cols - 1)
        + (config.n_rows - 1) * config.n_cols
        - (config.n_rooms - 1) * (config.n_rows - len(config.door_rows))
    )
    L = normalized_laplacian(W)
    np.testing.assert_allclose(L.toarray(), normalized_laplacian(dense_adjacency(config)), atol=1e-15)


def test_scaled_rooms_start_at_the_thesis_grid_and_grow():
    assert pvf_scaling.scaled_rooms(330) == RoomsConfig()
    big = pvf_scaling.scaled_rooms(100_000)
    assert big.n_states >= 100_000 and big.n_rooms == 3 and big.n_rows == big.room_width + 1
    smaller = RoomsConfig(
        n_rows=big.n_rows - 1, n_cols=3 * (big.room_width - 1), room_width=big.room_width - 1, goal=(1, 1)
    )
    assert smaller.n_states < 100_000  # the smallest such grid
    jobs = pvf_scaling.scaling_jobs("smoke")
    sizes = [job.config.n_states for job, _ in jobs]
    assert sizes[0] == 330 and sizes == sorted(set(sizes)) and len(sizes) == pvf_scaling.N_SIZES
    assert sizes[-1] >= profiles.budget("pvf", "smoke")["scaling_max_states"]
    assert all(job.dense == (job.config.n_states <= 1_500) for job, _ in jobs)


def test_sparse_and_dense_eigensolvers_agree_on_a_small_grid():
    config = RoomsConfig(
        n_rows=9, n_cols=24, room_width=8, door_rows=(3,), goal=(9, 24)
    )  # no repeated eigenvalues
    point = pvf_scaling.scaling_run(pvf_scaling.ScalingJob(config, k=8), 0)
    assert point.n_states == 216 and point.dense_run
    assert point.eigenvalue_diff < 1e-10 and point.subspace_sine < 1e-8
    assert point.oversampled_diff < 1e-10 and point.oversampled_sine < 1e-8
    assert point.missed == 0 and point.repeated == 0
    assert point.eigenvalues[0] == pytest.approx(0.0, abs=1e-12)
    assert point.dense_matrix == 216 * 216 * 8 and 0 < point.sparse_matrix < point.dense_matrix
    assert point.sparse_factor > 0 and point.sparse_peak > 0 and point.dense_peak > 0
    skipped = pvf_scaling.scaling_run(pvf_scaling.ScalingJob(config, k=8, dense=False), 0)
    assert not skipped.dense_run and skipped.dense_memory == 0 and np.isnan(skipped.eigenvalue_diff)


def test_missed_eigenvalues_are_counted_as_multisets():
    ref = np.array([0.0, 1.0, 1.0, 1.0, 2.0])
    assert pvf_scaling._unmatched(np.array([0.0, 1.0, 1.0, 2.0, 3.0]), ref, 1e-8) == 1
    assert pvf_scaling._unmatched(ref, ref, 1e-8) == 0
    assert pvf_scaling._tolerance(np.array([0.0, 2e-3])) == pytest.approx(2e-11)


def test_larger_domain_experiments_keep_the_thesis_settings():
    assert set(pvf_scaling.LARGER) == {
        "larger-goal-domain",
        "larger-goal-policy-0.30",
        "larger-goal-policy-0.10",
        "larger-tilt-towards",
        "larger-tilt-against",
        "larger-tilt-against-0.10",
    }
    for id, (exp, counterpart, _) in pvf_scaling.LARGER.items():
        base = pvf.EXPERIMENTS[counterpart]
        assert exp.pvf == base.pvf and exp.lspi == base.lspi and exp.steps == base.steps
        assert exp.source.n_cols == 50 and exp.targets[0].n_cols == 50
        assert exp.episodes == base.episodes * 550 // 330
    assert pvf_scaling.LARGER["larger-goal-domain"][0].targets[0].goal == (8, 47)
    assert pvf_scaling.LARGER["larger-tilt-against"][0].source.tilt == "against"
    assert pvf_scaling.larger_experiment("larger-tilt-against", "smoke").episodes == 25_000
    assert len(pvf_scaling.larger_seeds("smoke")) == 1
    assert pvf_scaling.larger_seeds("book") == pvf.seeds("book")[:3]
    with pytest.raises(ValueError, match="unknown larger-domain experiment"):
        pvf_scaling.larger_experiment("nope")


def test_a_larger_domain_run_is_deterministic():
    exp = dataclasses.replace(pvf_scaling.LARGER["larger-goal-policy-0.30"][0], episodes=20)
    first, second = pvf.transfer_run(exp, 5), pvf.transfer_run(exp, 5)
    np.testing.assert_array_equal(first.targets[0].curve, second.targets[0].curve)
    np.testing.assert_array_equal(first.pvfs, second.pvfs)
    assert first.pvfs.shape == (550 * 4, 24)
    assert first.targets[0].goal == (8, 47) and first.n_source_samples == 20 * 150
    assert first.targets[0].optimum == pytest.approx(pvf.optimal_performance(exp.targets[0]))


def test_figures_are_registered_in_this_chapter():
    for id in ("pvf/scaling", "pvf/larger-domain"):
        assert book.declared(id).notebook == pvf_scaling.NOTEBOOK
    assert book.figure("pvf/scaling").compute is pvf_scaling.scaling
