"""Beyond thesis 000 (Ferrante 2007): how PVF extraction scales, and the transfer study in a larger domain.

Neither experiment is in the thesis; both ask how far its conclusions reach.

**Scaling.** The thesis works with one 11 x 30 grid, where every operator fits in memory as a dense
matrix. Here the grid's own graph (an edge for every open move between two cells, walls cut) is built
sparse, without the dense ``(S, A, S)`` model of :func:`~thesis_lib.pvf.domain.three_rooms`
(:func:`grid_adjacency`), for three-room grids from the thesis's 330 states up to the profile's
``scaling_max_states``. The ``k = 24`` smoothest eigenvectors of its normalized Laplacian come from
:func:`~thesis_lib.pvf.basis.smoothest_eigenvectors` twice: on the sparse matrix (ARPACK's
``eigsh`` in shift-invert mode) and, while the grid has at most ``scaling_dense_max`` states, on the
dense matrix (LAPACK through ``scipy.linalg.eigh``). One job, :func:`scaling_run`, is one grid size:
wall time on one BLAS thread, memory, and the agreement of the two solvers.

The grid's spectrum has exactly repeated eigenvalues when the door row is the rooms' mirror line (an
odd number of rows, as in the thesis's 11): a mode of one room that is odd about that row vanishes on
every door, so it is an eigenvector of the whole grid in each of the identical rooms.
A Krylov solver started from one vector can miss a copy of such an eigenvalue, so the sparse solve is
also run oversampled (``k + OVERSAMPLE`` eigenpairs asked, the first ``k`` kept) and both are checked
against the dense one.

**A larger domain.** Six of the thesis's transfer experiments (goal transfer from the corner to an
interior goal with domain and policy PVFs; domain transfer from the tilted grids) rerun with the
thesis's PVF and LSPI settings in a grid of :data:`LARGER_ROOMS` rooms side by side (11 x 50), the
sample sizes scaled with the number of states. Each runs through
:func:`~thesis_lib.pvf.experiments.transfer_run`, so its seeding is that of the Part.
"""

from __future__ import annotations

import dataclasses
import time
import tracemalloc
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from thesis_lib.core.profiles import budget, current_profile
from thesis_lib.core.runner import run_jobs, warm_cache
from thesis_lib.core.stats import mean_ci
from thesis_lib.pvf import experiments as pvf
from thesis_lib.pvf.basis import smoothest_eigenvectors
from thesis_lib.pvf.domain import EAST, NORTH, SOUTH, WEST, RoomsConfig
from thesis_lib.pvf.experiments import EXPERIMENTS, THESIS_OUTCOMES, Experiment, SummaryRow, TargetRun
from thesis_lib.pvf.laplacians import normalized_laplacian

NOTEBOOK = "notebooks/pvf/beyond.md"

#: Number of PVFs of the scaling study (the thesis's k).
K = 24

#: Number of grid sizes of the scaling study, log-spaced in the number of states.
N_SIZES = 8

#: The thesis's grid: the smallest size of the scaling study.
BASE_STATES = 330

#: Extra eigenpairs of the oversampled sparse solve (``k + OVERSAMPLE`` asked, the first ``k`` kept).
OVERSAMPLE = 4

#: Eigenvalues closer than this, relative to the largest of the ``k``, count as equal (repeated
#: eigenvalues; eigenvalues one solve lacks). The solvers agree to about 1e-16 absolute.
EIGENVALUE_RTOL = 1e-8


# --- the grid's own graph, built sparse -----------------------------------------------------------------


def _open_east(config: RoomsConfig) -> np.ndarray:
    """``(n_rows, n_cols - 1)`` bool: the move from ``(row, col)`` to ``(row, col + 1)`` is open.

    A thin wall stands east of every column that is a multiple of ``room_width`` (except the last,
    which is the border); it is open in the rows of ``door_rows``.
    """
    west_cols = np.arange(1, config.n_cols)
    wall = (west_cols % config.room_width == 0)[None, :]
    door = np.isin(np.arange(1, config.n_rows + 1), config.door_rows)[:, None]
    return ~wall | door


def grid_blocked(config: RoomsConfig) -> np.ndarray:
    """``(S, 4)`` bool: the move of each action (north, south, west, east) hits the border or a wall.

    The same array as :attr:`~thesis_lib.pvf.domain.ThreeRooms.blocked`, from the geometry alone
    (``n_rows``, ``n_cols``, ``room_width``, ``door_rows``), in ``O(S)`` memory.
    """
    n_rows, n_cols = config.n_rows, config.n_cols
    opened = np.zeros((n_rows, n_cols, 4), dtype=bool)
    opened[1:, :, NORTH] = True
    opened[:-1, :, SOUTH] = True
    opened[:, :-1, EAST] = _open_east(config)
    opened[:, 1:, WEST] = opened[:, :-1, EAST]
    return ~opened.reshape(n_rows * n_cols, 4)


def grid_adjacency(config: RoomsConfig) -> sp.csr_array:
    """The grid's own graph as a sparse ``(S, S)`` 0/1 matrix: ``W[s, s'] = 1`` when one move joins them.

    States are numbered as in :func:`~thesis_lib.pvf.domain.state_index` (row-major, 1-indexed
    cells). The matrix is symmetric with a zero diagonal; it has ``2 * n_edges`` stored entries.
    """
    n_rows, n_cols = config.n_rows, config.n_cols
    index = np.arange(n_rows * n_cols, dtype=np.int64).reshape(n_rows, n_cols)
    east = _open_east(config)
    u = np.concatenate([index[:, :-1][east], index[:-1, :].ravel()])
    v = np.concatenate([index[:, 1:][east], index[1:, :].ravel()])
    rows, cols = np.concatenate([u, v]), np.concatenate([v, u])
    n = n_rows * n_cols
    return sp.csr_array((np.ones(len(rows)), (rows, cols)), shape=(n, n))


def scaled_rooms(min_states: int, n_rooms: int = 3) -> RoomsConfig:
    """The smallest grid of ``n_rooms`` rooms side by side, each ``w + 1`` rows by ``w`` columns (the
    thesis's rooms are 11 x 10), with at least ``min_states`` states; every wall has one door, in the
    middle row (row 6 for ``w = 10``); the goal in the south-east corner."""
    if min_states < 1 or n_rooms < 1:
        raise ValueError(f"min_states and n_rooms must be positive, got {min_states}, {n_rooms}")
    width = 1
    while (width + 1) * width * n_rooms < min_states:
        width += 1
    n_rows, n_cols = width + 1, width * n_rooms
    return RoomsConfig(
        n_rows=n_rows, n_cols=n_cols, room_width=width, door_rows=(n_rows // 2 + 1,), goal=(n_rows, n_cols)
    )


# --- scaling: one job per grid size ----------------------------------------------------------------------


@dataclass(frozen=True)
class ScalingJob:
    """One grid of the scaling study: its geometry, ``k``, and whether the dense solver runs too."""

    config: RoomsConfig
    k: int = K
    dense: bool = True


@dataclass(frozen=True)
class ScalingPoint:
    """Cost of the ``k`` smoothest eigenvectors of one grid's normalized Laplacian, and the agreement
    of the two solvers. Times in seconds on one BLAS thread; memory in bytes; ``nan`` / 0 where the
    dense solver did not run."""

    n_rows: int
    n_cols: int
    room_width: int
    n_states: int
    n_edges: int
    build_s: float  # sparse adjacency and normalized Laplacian
    sparse_s: float  # smoothest_eigenvectors on the CSR Laplacian (eigsh, shift-invert)
    oversampled_s: float  # the same with k + OVERSAMPLE eigenpairs, of which the first k are kept
    sparse_matrix: int  # CSR storage of the Laplacian: data + indices + indptr
    sparse_peak: int  # tracemalloc peak during the sparse call (arrays, ARPACK workspace), a separate call
    sparse_factor: int  # SuperLU factors of L - sigma I (C memory, which tracemalloc does not see)
    dense_s: float  # smoothest_eigenvectors on the dense Laplacian (scipy.linalg.eigh)
    dense_matrix: int  # n^2 * 8, the dense Laplacian's storage (what it would take, also where not run)
    dense_peak: int  # tracemalloc peak during the dense call (LAPACK's copy and workspace)
    eigenvalue_diff: float  # max |lambda_sparse - lambda_dense|
    subspace_sine: float  # sine of the largest principal angle between the two k-dimensional subspaces
    oversampled_diff: float  # the same two for the oversampled sparse solve
    oversampled_sine: float
    sparse_vs_oversampled: float  # max |lambda| difference of the two sparse solves (every size)
    missed: int  # eigenvalues of the reference (dense, else oversampled) that the plain sparse solve lacks
    repeated: int  # of the reference's k eigenvalues, how many equal the one before (EIGENVALUE_RTOL)
    eigenvalues: np.ndarray  # (k,) the reference eigenvalues (dense where it ran, else oversampled)

    @property
    def dense_run(self) -> bool:
        return bool(np.isfinite(self.dense_s))

    @property
    def sparse_memory(self) -> int:
        """The sparse solver's footprint: the matrix, its LU factors and the traced peak."""
        return self.sparse_matrix + self.sparse_factor + self.sparse_peak

    @property
    def dense_memory(self) -> int:
        """The dense solver's footprint: the matrix and the traced peak (0 where not run)."""
        return self.dense_matrix + self.dense_peak if self.dense_run else 0


def _tolerance(values: np.ndarray) -> float:
    return EIGENVALUE_RTOL * max(float(np.max(np.abs(values))), 1e-300)


def _unmatched(found: np.ndarray, reference: np.ndarray, tol: float) -> int:
    """How many of ``reference`` (sorted) have no partner in ``found`` (sorted), as multisets."""
    i = j = matched = 0
    while i < len(found) and j < len(reference):
        if abs(found[i] - reference[j]) <= tol:
            matched, i, j = matched + 1, i + 1, j + 1
        elif found[i] < reference[j]:
            i += 1
        else:
            j += 1
    return len(reference) - matched


def _agreement(values, vectors, ref_values, ref_vectors) -> tuple[float, float]:
    """Max eigenvalue difference and sine of the largest principal angle between the subspaces."""
    from scipy.linalg import subspace_angles

    return (
        float(np.max(np.abs(values - ref_values))),
        float(np.sin(np.max(subspace_angles(vectors, ref_vectors)))),
    )


def _timed(fn, *args):
    """``fn(*args)`` and its wall time, then the peak of the allocations traced during a second call.

    Tracing slows every allocation down, which distorts the times of small problems, so the two are
    measured on separate calls (the solvers are deterministic: both calls do the same work)."""
    start = time.perf_counter()
    out = fn(*args)
    elapsed = time.perf_counter() - start
    tracemalloc.start()
    try:
        tracemalloc.reset_peak()
        fn(*args)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    return out, elapsed, int(peak)


def _lu_bytes(L: sp.csr_matrix) -> int:
    """Bytes of the SuperLU factors that ``eigsh``'s shift-invert mode computes for ``L`` (the same
    default shift as :func:`~thesis_lib.pvf.basis.smoothest_eigenvectors`, the same COLAMD
    ordering): values and row indices of ``L`` and ``U``, and their column pointers."""
    import scipy.sparse.linalg as spla

    sigma = -1e-6 * max(float(abs(L).sum(axis=1).max()), 1e-300)
    lu = spla.splu((L - sigma * sp.eye(L.shape[0], format="csr")).tocsc())
    factors = (lu.L, lu.U)
    return int(sum(f.data.nbytes + f.indices.nbytes + f.indptr.nbytes for f in factors))


def _warm_up() -> None:
    """Both solvers once on a tiny grid, so that no timed call pays for first-use set-up (imports,
    ARPACK's and LAPACK's first calls)."""
    L = normalized_laplacian(
        grid_adjacency(RoomsConfig(n_rows=4, n_cols=6, room_width=3, door_rows=(2,), goal=(1, 1)))
    )
    smoothest_eigenvectors(L, 4)
    smoothest_eigenvectors(L.toarray(), 4)


def scaling_run(job: ScalingJob, seed: int = 0) -> ScalingPoint:
    """Build one grid's sparse graph and normalized Laplacian, and time the eigensolvers on it: the
    sparse one for ``k`` and for ``k + OVERSAMPLE`` eigenpairs, the dense one if ``job.dense``.

    ``seed`` is unused (the study is deterministic; the sparse solver's start vector is fixed); it
    makes the job a ``(config, seed)`` pair for :func:`~thesis_lib.core.runner.run_jobs`. BLAS and LAPACK
    run on one thread inside the job, so that the times do not depend on the cores a worker shares.
    """
    from threadpoolctl import threadpool_limits

    del seed
    config = job.config
    with threadpool_limits(limits=1):
        _warm_up()
        start = time.perf_counter()
        W = grid_adjacency(config)
        L = normalized_laplacian(W)
        build_s = time.perf_counter() - start
        (values, vectors), sparse_s, sparse_peak = _timed(smoothest_eigenvectors, L, job.k)
        n = L.shape[0]
        start = time.perf_counter()
        o_values, o_vectors = smoothest_eigenvectors(L, min(job.k + OVERSAMPLE, n - 2))
        oversampled_s = time.perf_counter() - start
        o_values, o_vectors = o_values[: job.k], o_vectors[:, : job.k]
        factor = _lu_bytes(L)
        nan = float("nan")
        dense_s, dense_peak, diff, sine, o_diff, o_sine = nan, 0, nan, nan, nan, nan
        ref_values = o_values
        if job.dense:
            D = L.toarray()
            (d_values, d_vectors), dense_s, dense_peak = _timed(smoothest_eigenvectors, D, job.k)
            del D
            diff, sine = _agreement(values, vectors, d_values, d_vectors)
            o_diff, o_sine = _agreement(o_values, o_vectors, d_values, d_vectors)
            ref_values = d_values
    return ScalingPoint(
        n_rows=config.n_rows,
        n_cols=config.n_cols,
        room_width=config.room_width,
        n_states=n,
        n_edges=int(W.nnz // 2),
        build_s=build_s,
        sparse_s=sparse_s,
        oversampled_s=oversampled_s,
        sparse_matrix=int(L.data.nbytes + L.indices.nbytes + L.indptr.nbytes),
        sparse_peak=sparse_peak,
        sparse_factor=factor,
        dense_s=dense_s,
        dense_matrix=int(n) * int(n) * 8,
        dense_peak=dense_peak,
        eigenvalue_diff=diff,
        subspace_sine=sine,
        oversampled_diff=o_diff,
        oversampled_sine=o_sine,
        sparse_vs_oversampled=float(np.max(np.abs(values - o_values))),
        missed=_unmatched(values, ref_values, _tolerance(ref_values)),
        repeated=int(np.sum(np.diff(ref_values) <= _tolerance(ref_values))),
        eigenvalues=np.asarray(ref_values),
    )


def scaling_jobs(profile: str | None = None) -> list[tuple[ScalingJob, int]]:
    """The grids of the scaling study: :data:`N_SIZES` three-room grids whose sizes are log-spaced from
    the thesis's 330 states to the profile's ``scaling_max_states`` (each the smallest grid with at
    least that many states); the dense solver on those with at most ``scaling_dense_max`` states."""
    b = budget("pvf", profile)
    targets = np.geomspace(BASE_STATES, max(b["scaling_max_states"], BASE_STATES), N_SIZES)
    configs = list(dict.fromkeys(scaled_rooms(int(round(t))) for t in targets))
    return [(ScalingJob(c, K, c.n_states <= b["scaling_dense_max"]), 0) for c in configs]


@dataclass(frozen=True)
class ScalingResult:
    """The scaling study under one profile (figure ``pvf/scaling``)."""

    points: list[ScalingPoint]
    k: int
    dense_max: int
    oversample: int = OVERSAMPLE

    @property
    def disagreements(self) -> list[int]:
        """The sizes (states) where the plain sparse solve lacks an eigenvalue of the reference."""
        return [p.n_states for p in self.points if p.missed]

    def exponent(self, solver: str, what: str = "time") -> float:
        """Slope of ``log(time or memory)`` against ``log(states)`` by least squares over the sizes
        where ``solver`` (``"sparse"`` or ``"dense"``) ran: the empirical power of the cost."""
        pts = [p for p in self.points if solver == "sparse" or p.dense_run]
        if len(pts) < 2:
            return float("nan")
        y = [getattr(p, f"{solver}_s") if what == "time" else getattr(p, f"{solver}_memory") for p in pts]
        return float(np.polyfit(np.log([p.n_states for p in pts]), np.log(y), 1)[0])


def scaling(profile: str | None = None) -> ScalingResult:
    """:func:`scaling_run` over the grids of :func:`scaling_jobs` (cached), one at a time: two jobs
    side by side would share the cores' floating-point throughput and inflate each other's times."""
    jobs = scaling_jobs(profile)
    points = run_jobs(scaling_run, jobs, n_jobs=1, desc="PVF scaling")
    return ScalingResult(points, K, budget("pvf", profile)["scaling_dense_max"])


# --- a larger domain ------------------------------------------------------------------------------------

#: Rooms side by side in the larger domain (the thesis has three); 10 columns each, doors at row 6.
LARGER_ROOMS = 5
LARGER_COLS = 10 * LARGER_ROOMS
LARGER_CORNER = (11, LARGER_COLS)
LARGER_INTERIOR = (8, LARGER_COLS - 3)  # three cells in from the corner, as (8, 27) is from (11, 30)
LARGER_FLAT = RoomsConfig(n_cols=LARGER_COLS, goal=LARGER_CORNER)
LARGER_TARGET = RoomsConfig(n_cols=LARGER_COLS, goal=LARGER_INTERIOR)
LARGER_TOWARDS = RoomsConfig(n_cols=LARGER_COLS, goal=LARGER_CORNER, tilt="towards")
LARGER_AGAINST = RoomsConfig(n_cols=LARGER_COLS, goal=LARGER_CORNER, tilt="against")

#: Samples scale with the number of states (550 / 330).
SAMPLE_NUMERATOR, SAMPLE_DENOMINATOR = LARGER_FLAT.n_states, BASE_STATES


def _larger(
    id: str, counterpart: str, target: int, title: str, source: RoomsConfig, goal_task: RoomsConfig
) -> tuple[Experiment, str, int]:
    """The three-rooms experiment ``counterpart`` (its PVF and LSPI settings kept) in the larger domain,
    from ``source`` to the single target ``goal_task``; with the counterpart and its target index."""
    base = EXPERIMENTS[counterpart]
    exp = dataclasses.replace(
        base,
        id=id,
        section="beyond",
        title=title,
        source=source,
        targets=(goal_task,),
        episodes=base.episodes * SAMPLE_NUMERATOR // SAMPLE_DENOMINATOR,
    )
    return exp, counterpart, target


_move = f"{LARGER_CORNER} → {LARGER_INTERIOR}"

#: The larger-domain experiments: id -> (experiment, the three-rooms experiment it mirrors, its target).
LARGER: dict[str, tuple[Experiment, str, int]] = {
    entry[0].id: entry
    for entry in [
        _larger("larger-goal-domain", "goal-domain", 2, f"domain PVFs, {_move}", LARGER_FLAT, LARGER_TARGET),
        _larger(
            "larger-goal-policy-0.30",
            "goal-policy-0.30",
            0,
            f"policy PVFs ε = 0.3, {_move}",
            LARGER_FLAT,
            LARGER_TARGET,
        ),
        _larger(
            "larger-goal-policy-0.10",
            "goal-policy-0.10",
            0,
            f"policy PVFs ε = 0.1, {_move}",
            LARGER_FLAT,
            LARGER_TARGET,
        ),
        _larger(
            "larger-tilt-towards",
            "tilt-towards",
            0,
            "domain PVFs (k = 3), tilted towards → flat",
            LARGER_TOWARDS,
            LARGER_FLAT,
        ),
        _larger(
            "larger-tilt-against",
            "tilt-against",
            0,
            "domain PVFs (k = 6), tilted against → flat",
            LARGER_AGAINST,
            LARGER_FLAT,
        ),
        _larger(
            "larger-tilt-against-0.10",
            "tilt-against-0.10",
            0,
            "policy PVFs ε = 0.1 (k = 6), tilted against → flat",
            LARGER_AGAINST,
            LARGER_FLAT,
        ),
    ]
}


def larger_experiment(id: str, profile: str | None = None) -> Experiment:
    """The larger-domain experiment ``id`` with the profile's sample budget (episodes scaled as in
    :func:`~thesis_lib.pvf.experiments.experiment`)."""
    if id not in LARGER:
        raise ValueError(f"unknown larger-domain experiment {id!r}; experiments: " + ", ".join(LARGER))
    spec = LARGER[id][0]
    scale = budget("pvf", profile)["sample_percent"]
    return dataclasses.replace(spec, episodes=max(1, spec.episodes * scale // 100))


def larger_seeds(profile: str | None = None) -> list[int]:
    """The first ``larger_seeds`` seeds of the Part (the headline seed first)."""
    return pvf.seeds(profile)[: budget("pvf", profile)["larger_seeds"]]


def larger_runs(id: str, profile: str | None = None) -> list[pvf.TransferRun]:
    """:func:`~thesis_lib.pvf.experiments.transfer_run` of a larger-domain experiment over its seeds
    (cached)."""
    exp = larger_experiment(id, profile)
    return run_jobs(pvf.transfer_run, [(exp, seed) for seed in larger_seeds(profile)], desc=id)


def _summary_row(id: str, results: list[TargetRun], thesis: str) -> SummaryRow:
    at = np.array([r.converged_at for r in results])
    final = np.array([r.curve[-1] for r in results])
    mean, low, high = mean_ci(final)
    return SummaryRow(
        experiment=id,
        goal=results[0].goal,
        thesis=thesis,
        converged=int((at > 0).sum()),
        seeds=len(results),
        iterations=float(at[at > 0].mean()) if (at > 0).any() else float("nan"),
        cycles=int(sum(r.cycle > 0 for r in results)),
        final=float(mean),
        final_low=float(low),
        final_high=float(high),
        optimum=float(results[0].optimum),
    )


def larger_summary(profile: str | None = None) -> list[SummaryRow]:
    """Convergence and final performance (mean, 95% t interval over seeds) of every larger-domain
    experiment; ``thesis`` holds what the thesis reports for the three-rooms counterpart."""
    rows = []
    for id, (_, counterpart, target) in LARGER.items():
        results = [run.targets[0] for run in larger_runs(id, profile)]
        rows.append(_summary_row(id, results, "3 rooms: " + THESIS_OUTCOMES.get((counterpart, target), "")))
    return rows


@dataclass(frozen=True)
class ComparisonRow:
    """One larger-domain experiment next to its three-rooms counterpart (both over seeds)."""

    larger: SummaryRow
    three_rooms: SummaryRow

    @property
    def ratios(self) -> tuple[float, float]:
        """Final performance / optimum (means over seeds) in the three-rooms and in the larger domain."""
        return self.three_rooms.final / self.three_rooms.optimum, self.larger.final / self.larger.optimum


def comparison(profile: str | None = None) -> list[ComparisonRow]:
    """Every larger-domain experiment beside its three-rooms counterpart (:func:`pvf.summary`)."""
    larger = larger_summary(profile)
    rows = []
    for row, (_, counterpart, target) in zip(larger, LARGER.values()):
        rows.append(ComparisonRow(row, pvf.summary([counterpart], profile)[target]))
    return rows


@dataclass(frozen=True)
class LargerFigure:
    """Data of figure ``pvf/larger-domain``: the domain and one learning-performance panel per experiment."""

    domain: object  # the flat larger domain (for its map)
    marks: dict
    panels: list[dict]  # title, curves (seeds, max_iter), converged_at (seeds,), optimum


def larger_figure(profile: str | None = None) -> LargerFigure:
    panels = []
    for id, (exp, _, _) in LARGER.items():
        results = [run.targets[0] for run in larger_runs(id, profile)]
        panels.append(
            {
                "id": id,
                "title": exp.title,
                "curves": np.array([r.curve for r in results]),
                "converged_at": np.array([r.converged_at for r in results]),
                "optimum": results[0].optimum,
            }
        )
    return LargerFigure(pvf.grid_view(LARGER_FLAT), {"S": [LARGER_CORNER], "T": [LARGER_INTERIOR]}, panels)


def precompute(profile: str | None = None) -> int:
    """Cache every job of this chapter: the larger-domain runs side by side on every core, then the
    timed grids of the scaling study one at a time, with nothing else running. Returns how many jobs
    were computed."""
    profile = current_profile(profile)
    calls = [
        (pvf.transfer_run, larger_experiment(id, profile), seed)
        for id in LARGER
        for seed in larger_seeds(profile)
    ]
    computed = warm_cache(calls, desc="Part I beyond the thesis: larger domain")
    grids = [(scaling_run, job, seed) for job, seed in scaling_jobs(profile)]
    computed += warm_cache(grids, n_jobs=1, desc="Part I beyond the thesis: scaling")
    return computed
