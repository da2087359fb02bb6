"""Graphs, Laplacians and PVFs of thesis 000 (Ferrante 2007) against exact answers.

Spec sec. 2.3 (eigenvalue facts 1-9 of the normalized Laplacian), sec. 2.4 (solvers, ordering, signs),
sec. 2.6/2.9 (directed Laplacians, the symmetric-graph identity), sec. 2.8 (Algs 6-13) and claims
C22, C23, C25. Every fixture is a small random model or graph built here with numpy.
"""

import numpy as np
import pytest
import scipy.linalg
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from thesis_lib.pvf import basis as pvf
from thesis_lib.pvf import graphs, laplacians
from thesis_lib.pvf.basis import PVFConfig
from thesis_lib.pvf.graphs import GraphConfig
from thesis_lib.rl import tabular

# --- fixtures -------------------------------------------------------------------------------------------


def random_graph(rng, n, p=0.3, *, weighted=False, connected=True):
    """A random undirected graph without self-loops; ``connected`` adds a random spanning path."""
    upper = np.triu(rng.random((n, n)) < p, 1).astype(float)
    if connected:
        order = rng.permutation(n)
        upper[np.minimum(order[:-1], order[1:]), np.maximum(order[:-1], order[1:])] = 1.0
    if weighted:
        upper *= rng.uniform(0.1, 2.0, size=(n, n))
    return upper + upper.T


def complete_graph(n):
    return np.ones((n, n)) - np.eye(n)


def cycle_graph(n):
    A = np.zeros((n, n))
    i = np.arange(n)
    A[i, (i + 1) % n] = A[(i + 1) % n, i] = 1.0
    return A


def path_graph(n):
    return np.diag(np.ones(n - 1), 1) + np.diag(np.ones(n - 1), -1)


def grid_graph(rows, cols):
    """Sparse 4-neighbour grid graph."""
    index = np.arange(rows * cols).reshape(rows, cols)
    pairs = [(index[:, :-1].ravel(), index[:, 1:].ravel()), (index[:-1, :].ravel(), index[1:, :].ravel())]
    i = np.concatenate([p[0] for p in pairs])
    j = np.concatenate([p[1] for p in pairs])
    A = sp.coo_matrix((np.ones(len(i)), (i, j)), shape=(rows * cols,) * 2)
    return (A + A.T).tocsr()


def block_diagonal(*blocks):
    return scipy.linalg.block_diag(*blocks)


def random_stochastic(rng, n, *, density=1.0):
    M = rng.random((n, n)) * (rng.random((n, n)) < density)
    M[np.arange(n), rng.integers(n, size=n)] += 0.1  # no empty row
    return M / M.sum(axis=1, keepdims=True)


def random_model(rng, S, A, branching=3):
    T = np.zeros((S, A, S))
    for s in range(S):
        for a in range(A):
            T[s, a, rng.choice(S, size=min(branching, S), replace=False)] = rng.dirichlet(
                np.ones(min(branching, S))
            )
    return T


def sample(rng, T, n, goal=None):
    """Uniform random ``(s, a)`` pairs, ``s' ~ T``, ``r = 1`` on entering ``goal``."""
    S, A, _ = T.shape
    s = rng.integers(S, size=n)
    a = rng.integers(A, size=n)
    cumulative = np.cumsum(T[s, a], axis=1)
    s_next = np.minimum((cumulative < rng.random(n)[:, None]).sum(axis=1), S - 1)
    r = np.zeros(n) if goal is None else ((s_next == goal) & (s != goal)).astype(float)
    return s, a, s_next, r


def spectrum(W):
    return np.linalg.eigvalsh(laplacians.normalized_laplacian(W))


def same_up_to_sign(x, y, atol=1e-8):
    return np.allclose(x, y, atol=atol) or np.allclose(x, -y, atol=atol)


# --- the Laplacians (Defs 3-6) ----------------------------------------------------------------------------


def test_laplacians_follow_defs_5_and_6_entrywise():
    rng = np.random.default_rng(0)
    W = random_graph(rng, 7, weighted=True)
    W[2, 2] = 0.7  # a self-loop
    W[:, 5] = W[5, :] = 0.0  # an isolated vertex
    d = W.sum(axis=0)
    L = laplacians.combinatorial_laplacian(W)
    NL = laplacians.normalized_laplacian(W)
    for u in range(7):
        for v in range(7):
            assert L[u, v] == pytest.approx(d[v] - W[u, v] if u == v else -W[u, v])
            if u == v:
                expected = 1 - W[v, v] / d[v] if d[v] else 0.0
            else:
                expected = -W[u, v] / np.sqrt(d[u] * d[v]) if W[u, v] else 0.0
            assert NL[u, v] == pytest.approx(expected, abs=1e-15)
    assert np.all(NL[5] == 0)  # Def. 6: the isolated vertex has a zero row
    assert np.array_equal(NL, NL.T)


def test_sparse_and_dense_laplacians_agree():
    rng = np.random.default_rng(1)
    W = random_graph(rng, 20, weighted=True)
    W[3, :] = W[:, 3] = 0.0
    Ws = sp.csr_matrix(W)
    assert np.allclose(laplacians.degrees(Ws), laplacians.degrees(W))
    for f in (
        laplacians.combinatorial_laplacian,
        laplacians.normalized_laplacian,
        laplacians.random_walk_matrix,
    ):
        out = f(Ws)
        assert sp.issparse(out)
        assert np.allclose(out.toarray(), f(W), atol=1e-15)
    P = laplacians.random_walk_matrix(W)
    assert np.allclose(P.sum(axis=1), 1.0)
    assert P[3, 3] == 1.0  # zero degree: a self-loop
    with pytest.raises(ValueError, match="non-negative"):
        laplacians.normalized_laplacian(-W)
    with pytest.raises(ValueError, match="square"):
        laplacians.degrees(np.ones((2, 3)))


# --- eigenvalue facts 1-9 of the normalized Laplacian (spec sec. 2.3) ------------------------------------


def test_fact_1_trace_is_n_without_self_loops():
    rng = np.random.default_rng(2)
    for n in (5, 12, 30):
        W = random_graph(rng, n, weighted=True)
        lam = spectrum(W)
        assert lam.sum() == pytest.approx(n, abs=1e-10)
        W[0, 0] = 0.5  # a self-loop lowers the sum below n
        assert spectrum(W).sum() < n - 1e-6


@pytest.mark.parametrize("n", [2, 3, 5, 9])
def test_fact_2_complete_graph(n):
    lam = spectrum(complete_graph(n))
    assert np.allclose(lam, [0.0] + [n / (n - 1)] * (n - 1), atol=1e-12)


def test_facts_3_4_5_bounds_for_connected_non_complete_graphs():
    rng = np.random.default_rng(3)
    for _ in range(20):
        n = int(rng.integers(4, 16))
        W = random_graph(rng, n, p=0.4, weighted=bool(rng.integers(2)))
        if np.all(W + np.eye(n) > 0):  # complete
            continue
        lam = spectrum(W)
        assert 1e-10 < lam[1] <= 1.0 + 1e-12  # fact 5 (connected), fact 4 (not complete)
        assert lam[1] <= n / (n - 1) <= lam[-1] + 1e-12  # fact 3


def test_fact_6_zero_eigenvalues_count_the_components():
    rng = np.random.default_rng(4)
    for n_components in (1, 2, 4):
        W = block_diagonal(
            *[random_graph(rng, int(rng.integers(3, 8)), weighted=True) for _ in range(n_components)]
        )
        W = W[np.ix_(perm := rng.permutation(len(W)), perm)]  # hide the block structure
        assert connected_components(W, directed=False)[0] == n_components
        lam = spectrum(W)
        assert np.all(np.abs(lam[:n_components]) < 1e-10)
        assert lam[n_components] > 1e-6
        values, _ = pvf.smoothest_eigenvectors(laplacians.normalized_laplacian(W), n_components + 1)
        assert np.sum(np.abs(values) < 1e-10) == n_components


def test_facts_7_8_at_most_two_with_equality_iff_a_bipartite_component():
    rng = np.random.default_rng(5)
    for _ in range(10):
        assert spectrum(random_graph(rng, 15, weighted=True)).max() <= 2 + 1e-12
    even, odd = cycle_graph(8), cycle_graph(7)
    half = (rng.random((4, 5)) < 0.6).astype(float)
    half[0] = 1.0
    half[:, 0] = 1.0  # connected bipartite graph with sides of 4 and 5
    bipartite = np.block([[np.zeros((4, 4)), half], [half.T, np.zeros((5, 5))]])
    assert spectrum(even).max() == pytest.approx(2.0, abs=1e-12)
    assert spectrum(bipartite).max() == pytest.approx(2.0, abs=1e-12)
    assert spectrum(odd).max() < 2 - 1e-3
    assert spectrum(complete_graph(5)).max() < 2 - 1e-3
    assert spectrum(block_diagonal(odd, bipartite)).max() == pytest.approx(2.0, abs=1e-12)  # "some component"
    assert spectrum(block_diagonal(odd, complete_graph(4))).max() < 2 - 1e-3


def test_fact_9_spectrum_of_a_union():
    rng = np.random.default_rng(6)
    A, B = random_graph(rng, 6, weighted=True), random_graph(rng, 9, weighted=True)
    union = np.sort(np.concatenate([spectrum(A), spectrum(B)]))
    assert np.allclose(spectrum(block_diagonal(A, B)), union, atol=1e-12)


# --- eigen-solvers, ordering and signs (spec sec. 2.4) --------------------------------------------------


def reference_eigh(M):
    values, vectors = np.linalg.eigh(M.toarray() if sp.issparse(M) else M)
    return values, vectors


def test_sparse_and_dense_solvers_match_numpy_on_a_grid():
    W = grid_graph(12, 25)  # 300 nodes
    L = laplacians.normalized_laplacian(W)
    ref_values, ref_vectors = reference_eigh(L)
    gaps = np.diff(ref_values)
    k = 1 + int(np.flatnonzero(gaps[10:30] > 1e-6)[0]) + 10  # a k at a spectral gap
    for M in (L, L.toarray()):
        values, vectors = pvf.smoothest_eigenvectors(M, k)
        assert np.allclose(values, ref_values[:k], atol=1e-10)
        assert np.allclose(vectors.T @ vectors, np.eye(k), atol=1e-10)
        assert np.allclose(vectors @ vectors.T, ref_vectors[:, :k] @ ref_vectors[:, :k].T, atol=1e-8)
        simple = np.flatnonzero(
            (np.diff(ref_values[: k + 1], prepend=-1.0)[:k] > 1e-6)
            & (np.diff(ref_values[: k + 1])[:k] > 1e-6)
        )
        for j in simple:
            assert same_up_to_sign(vectors[:, j], ref_vectors[:, j])
    # the largest end, on D^{-1/2} W D^{-1/2}
    S = sp.identity(300, format="csr") - L
    values, vectors = pvf.smoothest_eigenvectors(S, 6, which="largest")
    assert np.allclose(values, 1 - ref_values[:6], atol=1e-10)
    assert np.all(np.diff(values) <= 0)


def test_sparse_solver_spans_degenerate_eigenspaces():
    L = laplacians.combinatorial_laplacian(grid_graph(10, 10))  # square grid: repeated eigenvalues
    ref_values, ref_vectors = reference_eigh(L)
    k = 1 + int(np.flatnonzero(np.diff(ref_values)[8:] > 1e-6)[0]) + 8  # a k at a spectral gap
    assert np.any(np.diff(ref_values[:k]) < 1e-9)  # really degenerate
    values, vectors = pvf.smoothest_eigenvectors(L, k)
    assert np.allclose(values, ref_values[:k], atol=1e-10)
    assert np.allclose(vectors @ vectors.T, ref_vectors[:, :k] @ ref_vectors[:, :k].T, atol=1e-8)


def test_path_graph_eigenvectors_are_cosines():
    n = 50
    i = np.arange(n)
    for L in (
        laplacians.combinatorial_laplacian(path_graph(n)),
        laplacians.combinatorial_laplacian(sp.csr_matrix(path_graph(n))),
    ):
        values, vectors = pvf.smoothest_eigenvectors(L, 5)
        for k in range(5):
            mode = np.cos(np.pi * k * (i + 0.5) / n)
            mode /= np.linalg.norm(mode)
            assert values[k] == pytest.approx(2 - 2 * np.cos(np.pi * k / n), abs=1e-12)
            assert same_up_to_sign(vectors[:, k], mode, atol=1e-9)


def test_solver_is_deterministic_and_orients_signs():
    rng = np.random.default_rng(7)
    L = laplacians.normalized_laplacian(sp.csr_matrix(random_graph(rng, 200, p=0.03, weighted=True)))
    first = pvf.smoothest_eigenvectors(L, 8)
    second = pvf.smoothest_eigenvectors(L, 8)
    assert np.array_equal(first[0], second[0]) and np.array_equal(first[1], second[1])
    vectors = first[1]
    top = np.argmax(np.abs(vectors), axis=0)
    assert np.all(vectors[top, np.arange(8)] > 0)
    assert first[0][0] == pytest.approx(0.0, abs=1e-10)


def test_trivial_eigenvector_is_the_square_root_of_the_degrees():
    rng = np.random.default_rng(8)
    W = random_graph(rng, 40, weighted=True)
    values, vectors = pvf.smoothest_eigenvectors(laplacians.normalized_laplacian(W), 3)
    root = np.sqrt(W.sum(axis=1))
    assert values[0] == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(vectors[:, 0], root / np.linalg.norm(root), atol=1e-10)


def test_solver_rejects_bad_arguments():
    with pytest.raises(ValueError, match="k must"):
        pvf.smoothest_eigenvectors(np.eye(3), 4)
    with pytest.raises(ValueError, match="which"):
        pvf.smoothest_eigenvectors(np.eye(3), 1, which="middle")


# --- C22: P and I - P share eigenvectors ----------------------------------------------------------------


def test_c22_random_walk_largest_equals_laplacian_smallest():
    rng = np.random.default_rng(9)
    n, k = 25, 6
    # (a) a symmetric doubly stochastic W: D = I, so L = D - W = I - P, both symmetric
    Q = [np.eye(n)[rng.permutation(n)] for _ in range(4)]
    weights = rng.dirichlet(np.ones(4))
    W = sum(w * (q + q.T) / 2 for w, q in zip(weights, Q))
    P, which_P = laplacians.graph_operator(W, "random_walk")
    L, which_L = laplacians.graph_operator(W, "combinatorial")
    assert (which_P, which_L) == ("largest", "smallest")
    assert np.allclose(L, np.eye(n) - P, atol=1e-15)
    rho, x = pvf.smoothest_eigenvectors(P, k, which=which_P)
    lam, y = pvf.smoothest_eigenvectors(L, k, which=which_L)
    assert np.allclose(lam, 1 - rho, atol=1e-12)
    assert np.allclose(x @ x.T, y @ y.T, atol=1e-8)
    # (b) a reversible random walk P = D^{-1} W (not symmetric, real spectrum): P versus I - P
    P = laplacians.random_walk_matrix(random_graph(rng, n, weighted=True))
    rho, x = pvf.smoothest_eigenvectors(P, k, which="largest")
    lam, y = pvf.smoothest_eigenvectors(laplacians.combinatorial_laplacian(P), k, which="smallest")
    assert rho[0] == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(lam, 1 - rho, atol=1e-10)
    for j in range(k):
        assert same_up_to_sign(x[:, j], y[:, j], atol=1e-7)
        assert np.allclose(P @ x[:, j], rho[j] * x[:, j], atol=1e-10)


# --- C25: Petrik's decomposition ----------------------------------------------------------------------


def test_c25_petrik_decomposition_and_bound():
    rng = np.random.default_rng(10)
    n, gamma = 12, 0.9
    P = random_stochastic(rng, n)
    r = rng.standard_normal(n)
    V = np.linalg.solve(np.eye(n) - gamma * P, r)
    eta, X = np.linalg.eig(P)
    assert np.allclose(np.linalg.norm(X, axis=0), 1.0)  # ||x_j||_2 = 1
    c = np.linalg.solve(X, r)
    d = c / (1 - gamma * eta)
    assert np.allclose(X @ d, V, atol=1e-10)  # V = sum_j c_j / (1 - gamma eta_j) x_j
    for size in (1, 4, 8):
        U = np.argsort(-np.abs(d))[:size]
        rest = np.setdiff1d(np.arange(n), U)
        approx = X[:, U] @ d[U]
        assert np.linalg.norm(V - approx) <= np.abs(d[rest]).sum() + 1e-10  # the bound over j not in U


# --- directed Laplacians, teleporting, power iteration (spec sec. 2.3, 2.6, 2.9) ---------------------


def test_symmetric_graph_identity_of_spec_2_9():
    rng = np.random.default_rng(11)
    W = rng.random((30, 30))
    W = W + W.T
    d = W.sum(axis=1)
    psi = laplacians.perron_vector(laplacians.random_walk_matrix(W))
    assert np.allclose(psi, d / d.sum(), atol=1e-12)
    directed, which = laplacians.graph_operator(W, "directed_normalized", eta=1.0)
    assert which == "smallest"
    assert np.abs(directed - laplacians.normalized_laplacian(W)).max() < 1e-12
    teleported, _ = laplacians.graph_operator(W, "directed_normalized", eta=0.95)
    assert 1e-6 < np.abs(teleported - laplacians.normalized_laplacian(W)).max() < 0.1  # "up to the teleport"


def test_perron_vector_matches_an_eigen_solve():
    rng = np.random.default_rng(12)
    P = laplacians.teleport(random_stochastic(rng, 40, density=0.2), 0.95)
    assert np.allclose(P.sum(axis=1), 1.0)
    psi = laplacians.perron_vector(P)
    values, vectors = np.linalg.eig(P.T)
    ref = np.real(vectors[:, np.argmin(np.abs(values - 1))])
    ref /= ref.sum()
    assert np.allclose(psi, ref, atol=1e-11)
    assert np.allclose(psi @ P, psi, atol=1e-12)
    assert np.allclose(laplacians.perron_vector(sp.csr_matrix(P)), psi, atol=1e-12)


def test_perron_vector_raises_on_a_periodic_chain():
    star = np.zeros((4, 4))
    star[0, 1:] = star[1:, 0] = 1.0  # bipartite: the walk has period 2
    with pytest.raises(RuntimeError, match="did not reach"):
        laplacians.perron_vector(laplacians.random_walk_matrix(star), max_iter=500)
    fixed = laplacians.perron_vector(laplacians.teleport(laplacians.random_walk_matrix(star), 0.95))
    assert fixed[0] > fixed[1]


def test_directed_laplacians_are_symmetric_psd_with_known_null_vectors():
    rng = np.random.default_rng(13)
    P = laplacians.teleport(random_stochastic(rng, 20, density=0.3))
    psi = laplacians.perron_vector(P)
    Ln = laplacians.directed_normalized_laplacian(P, psi)
    Lc = laplacians.directed_combinatorial_laplacian(P, psi)
    Psi, root = np.diag(psi), np.diag(np.sqrt(psi))
    assert np.allclose(Lc, Psi - (Psi @ P + P.T @ Psi) / 2, atol=1e-15)  # eq. 3.5
    assert np.allclose(
        Ln, np.eye(20) - (root @ P @ np.linalg.inv(root) + np.linalg.inv(root) @ P.T @ root) / 2
    )
    for L in (Ln, Lc):
        assert np.array_equal(L, L.T)
        assert np.linalg.eigvalsh(L).min() > -1e-12
    assert np.allclose(Ln @ np.sqrt(psi), 0.0, atol=1e-12)  # trivial eigenvector psi^{1/2}
    assert np.allclose(Lc @ np.ones(20), 0.0, atol=1e-12)
    with pytest.raises(ValueError, match="positive"):
        laplacians.directed_normalized_laplacian(P, np.r_[0.0, psi[1:]])
    with pytest.raises(ValueError, match="eta"):
        laplacians.teleport(P, 0.0)
    with pytest.raises(ValueError, match="row-stochastic"):
        laplacians.teleport(2 * P)


def test_graph_operator_kinds():
    rng = np.random.default_rng(14)
    W = random_graph(rng, 10, weighted=True)
    assert laplacians.OPERATORS["normalized"] == "smallest"  # Table 3.1 with the A26 fix
    for kind, which in laplacians.OPERATORS.items():
        M, got = laplacians.graph_operator(W, kind)
        assert got == which and M.shape == (10, 10)
        if kind != "random_walk":
            assert np.array_equal(M, M.T)
    with pytest.raises(ValueError, match="kind must be one of"):
        laplacians.graph_operator(W, "adjacency")


# --- multi-step graphs (Algs 8, 10-13) ---------------------------------------------------------------


def plain_sum(G, weights):
    total, power = np.zeros_like(G), np.eye(len(G))
    for w in weights:
        power = power @ G
        total += w * power
    return total


def test_t_step_is_the_matrix_power():
    rng = np.random.default_rng(15)
    G = random_stochastic(rng, 9, density=0.4)
    for t in (1, 2, 5, 10):
        expected = np.linalg.multi_dot([G] * t) if t > 1 else G
        assert np.allclose(graphs.multi_step(G, "t_step", t=t), expected, atol=1e-14)
        assert np.allclose(graphs.multi_step(sp.csr_matrix(G), "t_step", t=t).toarray(), expected, atol=1e-14)


def test_averaged_doubling_matches_the_plain_loop():
    rng = np.random.default_rng(16)
    G = random_stochastic(rng, 11, density=0.5)
    for N in [*range(1, 20), 32, 33, 150]:
        expected = plain_sum(G, np.full(N, 1.0 / N))
        got = graphs.multi_step(G, "averaged", horizon=N)
        assert np.allclose(got, expected, atol=1e-13), N
        assert np.allclose(got.sum(axis=1), 1.0, atol=1e-13)
    assert np.allclose(
        graphs.multi_step(sp.csr_matrix(G), "averaged", horizon=37).toarray(),
        plain_sum(G, np.full(37, 1 / 37)),
        atol=1e-13,
    )


@pytest.mark.parametrize("gamma", [0.0, 0.5, 0.9, 0.99])
def test_discounted_closed_form_matches_the_plain_sum(gamma):
    rng = np.random.default_rng(17)
    G = random_stochastic(rng, 12, density=0.4)
    for N in (1, 2, 3, 7, 150):
        i = np.arange(1, N + 1)
        expected = plain_sum(G, (1 - gamma) * gamma ** (i - 1) / (1 - gamma**N))
        for M in (G, sp.csr_matrix(G)):
            got = graphs.multi_step(M, "discounted", horizon=N, gamma=gamma)
            got = got.toarray() if sp.issparse(got) else got
            assert np.allclose(got, expected, atol=1e-13), (N, gamma)
            assert np.allclose(got.sum(axis=1), 1.0, atol=1e-13)
            assert got.min() >= 0.0


def test_multi_step_keeps_a_state_action_chain_stochastic_and_rejects_bad_arguments():
    rng = np.random.default_rng(18)
    T = random_model(rng, 10, 3)
    G = graphs.state_action_chain(T, graphs.epsilon_greedy(rng.integers(3, size=10), 0.2, 3))
    for kind in graphs.STEP_KINDS:
        out = graphs.multi_step(G, kind, t=4, horizon=20)
        assert np.allclose(out.sum(axis=1), 1.0, atol=1e-13) and out.min() >= -1e-15
    for kwargs, field in [
        ({"kind": "twice"}, "kind"),
        ({"kind": "t_step", "t": 0}, "t"),
        ({"kind": "averaged", "horizon": 0}, "horizon"),
        ({"kind": "discounted", "gamma": 1.0}, "gamma"),
    ]:
        with pytest.raises(ValueError, match=field):
            graphs.multi_step(G, **kwargs)


def test_symmetrize_modes():
    rng = np.random.default_rng(19)
    G = random_stochastic(rng, 8)
    W = graphs.symmetrize(G)
    assert np.array_equal(W, W.T) and np.allclose(W, G @ G.T)
    assert np.allclose(graphs.symmetrize(G, "sum"), (G + G.T) / 2)
    assert np.array_equal(graphs.symmetrize(G, "none"), G)
    Ws = graphs.symmetrize(sp.csr_matrix(G), "prod")
    assert sp.issparse(Ws) and np.allclose(Ws.toarray(), W)
    with pytest.raises(ValueError, match="mode=.* is not allowed; choose one of 'prod', 'sum', 'none'"):
        graphs.symmetrize(G, "GG'")


# --- C23: with t = 1 and G G^T the state-action graph does not depend on epsilon ---------------------


def test_c23_one_step_prod_symmetrised_sa_graph_is_independent_of_epsilon():
    rng = np.random.default_rng(20)
    S, A = 7, 3
    T = random_model(rng, S, A)
    policy = rng.integers(A, size=S)

    def normalized(eps, *, t=1, nodes="state_action"):
        pi = graphs.epsilon_greedy(policy, eps, A)
        G1 = graphs.state_action_chain(T, pi) if nodes == "state_action" else graphs.state_chain(T, pi)
        W = graphs.symmetrize(graphs.multi_step(G1, "t_step", t=t), "prod")
        return W, laplacians.normalized_laplacian(W)

    base_W, base_L = normalized(1.0)
    for eps in (0.05, 0.25, 0.5):
        W, L = normalized(eps)
        c = (1 - eps + eps / A) ** 2 + (A - 1) * (eps / A) ** 2  # sum_a' pi(a'|s')^2, the same for every s'
        assert np.allclose(W, c * base_W * A, atol=1e-14)  # base: sum_a' (1/A)^2 = 1/A
        assert np.allclose(L, base_L, atol=1e-12)
        assert not np.allclose(normalized(eps, t=2)[1], normalized(1.0, t=2)[1], atol=1e-6)  # t > 1 sees eps
        assert not np.allclose(
            normalized(eps, nodes="state")[1], normalized(1.0, nodes="state")[1], atol=1e-6
        )


# --- the estimated model, the policies and the chains (Algs 7, 9-13) --------------------------------


def test_estimate_model_counts_and_self_loops():
    s = np.array([0, 0, 0, 1, 1, 2])
    a = np.array([0, 0, 1, 0, 0, 1])
    s_next = np.array([1, 2, 1, 2, 2, 0])
    r = np.array([0.0, 1.0, 0.0, 2.0, 4.0, 0.5])
    T, R = graphs.estimate_model(s, a, s_next, r, 3, 2)
    assert np.allclose(T[0, 0], [0, 0.5, 0.5]) and R[0, 0] == 0.5
    assert np.allclose(T[0, 1], [0, 1, 0])
    assert np.allclose(T[1, 0], [0, 0, 1]) and R[1, 0] == 3.0
    assert np.allclose(T[1, 1], [0, 1, 0]) and R[1, 1] == 0.0  # unvisited: self-loop, never uniform
    assert np.allclose(T[2, 0], [0, 0, 1]) and np.allclose(T[2, 1], [1, 0, 0])
    assert np.allclose(T.sum(axis=2), 1.0)
    T_abs, R_abs = graphs.estimate_model(s, a, s_next, r, 3, 2, goal=2, goal_in_model="absorbing")
    assert np.allclose(T_abs[2], [[0, 0, 1], [0, 0, 1]]) and np.all(R_abs[2] == 0)
    assert np.array_equal(T_abs[:2], T[:2])
    T_none, R_none = graphs.estimate_model(s, a, s_next, None, 3, 2)
    assert np.array_equal(T_none, T) and np.all(R_none == 0)
    with pytest.raises(ValueError, match="needs the goal"):
        graphs.estimate_model(s, a, s_next, r, 3, 2, goal_in_model="absorbing")
    with pytest.raises(ValueError, match="goal_in_model=.* choose one of 'ordinary', 'absorbing'"):
        graphs.estimate_model(s, a, s_next, r, 3, 2, goal=2, goal_in_model="restart")
    with pytest.raises(ValueError, match="s_next must lie"):
        graphs.estimate_model(s, a, s_next + 1, r, 3, 2)


def test_estimate_model_converges_to_the_true_model():
    rng = np.random.default_rng(21)
    T = random_model(rng, 6, 2)
    s, a, s_next, _ = sample(rng, T, 60_000)
    T_hat, _ = graphs.estimate_model(s, a, s_next, None, 6, 2)
    assert np.abs(T_hat - T).max() < 0.03


def test_optimal_policy_on_a_chain_with_ties():
    # states 0-1-2-3 in a line, goal 3; action 0 stays, 1 moves right, 2 also moves right (a tie with 1)
    S, A = 4, 3
    T = np.zeros((S, A, S))
    for x in range(S):
        T[x, 0, x] = 1.0
        T[x, 1, min(x + 1, S - 1)] = T[x, 2, min(x + 1, S - 1)] = 1.0
    R = np.zeros((S, A))
    R[2, 1] = R[2, 2] = 1.0
    policy = graphs.optimal_policy(T, R, goal=3)
    assert np.array_equal(policy, [1, 1, 1, 0])  # ties to the lowest index; the goal's actions all tie


def test_optimal_policy_agrees_with_value_iteration_on_a_random_model():
    rng = np.random.default_rng(22)
    T = random_model(rng, 15, 4)
    R = rng.standard_normal((15, 4))
    T_goal, R_goal = T.copy(), R.copy()
    T_goal[0], R_goal[0] = 0.0, 0.0
    T_goal[0, :, 0] = 1.0
    terminal = np.zeros(15, bool)
    terminal[0] = True
    expected = tabular.value_iteration(
        tabular.FiniteMDP(P=T_goal, R=R_goal, gamma=0.9, terminal=terminal), tol=1e-12
    ).policy
    assert np.array_equal(graphs.optimal_policy(T, R, goal=0)[1:], expected[1:])


def test_epsilon_greedy():
    pi = graphs.epsilon_greedy(np.array([0, 2]), 0.4, 3)
    assert np.allclose(pi, [[0.4 / 3 + 0.6, 0.4 / 3, 0.4 / 3], [0.4 / 3, 0.4 / 3, 0.4 / 3 + 0.6]])
    assert np.allclose(graphs.epsilon_greedy(None, 1.0, 4, n_states=2), 0.25)
    assert np.allclose(graphs.epsilon_greedy(np.array([1, 0]), 1.0, 4), 0.25)
    for eps in (0.0, -0.1, 1.5):
        with pytest.raises(ValueError, match="epsilon"):
            graphs.epsilon_greedy(np.array([0]), eps, 2)
    with pytest.raises(ValueError, match="greedy policy"):
        graphs.epsilon_greedy(None, 0.5, 2, n_states=3)


def test_chains_match_their_definitions():
    rng = np.random.default_rng(23)
    S, A = 5, 3
    T = random_model(rng, S, A)
    pi = graphs.epsilon_greedy(rng.integers(A, size=S), 0.3, A)
    P = graphs.state_chain(T, pi)
    G = graphs.state_action_chain(T, pi)
    for s in range(S):
        for s2 in range(S):
            assert P[s, s2] == pytest.approx(sum(T[s, a, s2] * pi[s, a] for a in range(A)))
            for a in range(A):
                for a2 in range(A):
                    assert G[s * A + a, s2 * A + a2] == pytest.approx(T[s, a, s2] * pi[s2, a2])
    assert np.allclose(P.sum(axis=1), 1.0) and np.allclose(G.sum(axis=1), 1.0)
    uniform = graphs.state_action_chain(T, graphs.epsilon_greedy(None, 1.0, A, n_states=S))
    assert np.allclose(uniform, np.repeat(T.reshape(S * A, S), A, axis=1) / A)  # T(s'|s,a)/|A|
    deterministic = graphs.state_chain(T, np.zeros(S, dtype=int))
    assert np.allclose(deterministic, T[:, 0, :])


def test_count_walk_is_alg_7():
    s = np.array([0, 0, 0, 1, 2, 2])
    s_next = np.array([1, 1, 2, 0, 2, 0])
    P = graphs.count_walk(s, s_next, 4)
    assert np.allclose(P, [[0, 2 / 3, 1 / 3, 0], [1, 0, 0, 0], [0.5, 0, 0.5, 0], [0, 0, 0, 1]])
    assert np.allclose(graphs.count_walk(s, s_next, 4, sparse=True).toarray(), P)
    absorbing = graphs.count_walk(s, s_next, 4, goal=2, goal_in_model="absorbing")
    assert np.allclose(absorbing[2], [0, 0, 1, 0]) and np.allclose(absorbing[:2], P[:2])
    rng = np.random.default_rng(24)
    T = random_model(rng, 6, 3)
    s, a, s_next, _ = sample(rng, T, 5000)
    T_hat, _ = graphs.estimate_model(s, a, s_next, None, 6, 3)
    counts = np.array([np.bincount(a[s == x], minlength=3) for x in range(6)], float)
    weights = counts / counts.sum(axis=1, keepdims=True)  # the empirical random policy
    assert np.allclose(graphs.count_walk(s, s_next, 6), graphs.state_chain(T_hat, weights), atol=1e-12)


def test_distance_graph_is_alg_6():
    cells = np.array([[1, 1], [1, 2], [3, 4]])
    G = graphs.distance_graph(cells, delta=2.0)
    assert np.allclose(np.diag(G), 1.0) and np.array_equal(G, G.T)
    assert G[0, 2] == pytest.approx(np.exp(-((np.sqrt(13) / 2) ** 2)))
    assert graphs.distance_graph(cells, metric="manhattan")[0, 2] == pytest.approx(np.exp(-25))
    with pytest.raises(ValueError, match="delta"):
        graphs.distance_graph(cells, delta=0)
    with pytest.raises(ValueError, match="metric=.* is not allowed; choose one of 'euclidean', 'manhattan'"):
        graphs.distance_graph(cells, metric="chebyshev")


# --- configurations and the whole pipeline -----------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"nodes": "pairs"}, "nodes='pairs' is not allowed; choose one of 'state', 'state_action'"),
        ({"graph": "knn"}, "graph='knn' is not allowed; choose one of 'distance', 'random_walk', 'model'"),
        ({"steps": "two"}, "steps='two' .* choose one of 'one_step', 't_step', 'averaged', 'discounted'"),
        ({"symmetrize": "max"}, "symmetrize='max' is not allowed; choose one of 'prod', 'sum', 'none'"),
        ({"goal_in_model": "restart"}, "goal_in_model='restart' .* choose one of 'ordinary', 'absorbing'"),
        ({"metric": "cosine"}, "metric='cosine' is not allowed; choose one of 'euclidean', 'manhattan'"),
        ({"t": 0}, "t=0 must be an integer"),
        ({"t": 2.5}, "t=2.5 must be an integer"),
        ({"horizon": 0}, "horizon=0 must be an integer"),
        ({"gamma_graph": 1.0}, r"gamma_graph=1.0 must be a number in \[0.0, 1.0\)"),
        ({"gamma_graph": -0.1}, "gamma_graph=-0.1 must be"),
        ({"epsilon": 0.0}, "epsilon=0.0 must be"),
        ({"epsilon": 1.1}, "epsilon=1.1 must be"),
        ({"delta": -1.0}, "delta=-1.0 must be"),
        ({"graph": "distance", "nodes": "state_action", "steps": "one_step"}, "nodes must be 'state'"),
        ({"graph": "random_walk", "nodes": "state", "epsilon": 0.5}, "epsilon must be 1.0"),
        ({"graph": "distance", "nodes": "state", "steps": "t_step"}, "steps must be 'one_step'"),
    ],
)
def test_graph_config_rejects_bad_values(kwargs, field):
    with pytest.raises(ValueError, match=field):
        GraphConfig(**kwargs)


def test_pvf_config_rejects_bad_values():
    with pytest.raises(ValueError, match="operator='adjacency' is not allowed; choose one of"):
        PVFConfig(operator="adjacency")
    with pytest.raises(ValueError, match="k=0 must"):
        PVFConfig(k=0)
    with pytest.raises(ValueError, match="eta=0.0 must"):
        PVFConfig(eta=0.0)
    with pytest.raises(ValueError, match="symmetric graph"):
        PVFConfig(GraphConfig(symmetrize="none"), operator="normalized")
    PVFConfig(GraphConfig(symmetrize="none"), operator="directed_normalized")  # the Chung-proper variant


@pytest.fixture(scope="module")
def small_task():
    rng = np.random.default_rng(25)
    S, A, goal = 12, 3, 11
    T = random_model(rng, S, A)
    s, a, s_next, r = sample(rng, T, 20_000, goal)
    cells = np.stack(np.divmod(np.arange(S), 4), axis=1) + 1
    return {
        "n_states": S,
        "n_actions": A,
        "s": s,
        "a": a,
        "s_next": s_next,
        "r": r,
        "goal": goal,
        "cells": cells,
    }


def test_build_graph_composes_the_pieces(small_task):
    task = small_task
    S, A = task["n_states"], task["n_actions"]
    config = GraphConfig(nodes="state_action", graph="model", steps="discounted", epsilon=0.2, horizon=40)
    W = graphs.build_graph(config, **task)
    T_hat, R_hat = graphs.estimate_model(task["s"], task["a"], task["s_next"], task["r"], S, A)
    pi = graphs.epsilon_greedy(graphs.optimal_policy(T_hat, R_hat, task["goal"]), 0.2, A)
    G = graphs.multi_step(graphs.state_action_chain(T_hat, pi), "discounted", horizon=40)
    assert np.allclose(W, G @ G.T, atol=1e-14) and np.array_equal(W, W.T)
    state = graphs.build_graph(
        GraphConfig(nodes="state", steps="averaged", epsilon=0.2, symmetrize="sum"), **task
    )
    G = graphs.multi_step(graphs.state_chain(T_hat, pi), "averaged", horizon=150)
    assert np.allclose(state, (G + G.T) / 2, atol=1e-14)
    walk = graphs.build_graph(GraphConfig(nodes="state", graph="random_walk", steps="t_step", t=3), **task)
    P = graphs.count_walk(task["s"], task["s_next"], S)
    P3 = P @ P @ P
    assert np.allclose(walk, P3 @ P3.T, atol=1e-14)
    distance = graphs.build_graph(GraphConfig(nodes="state", graph="distance", steps="one_step"), **task)
    assert np.allclose(distance, graphs.distance_graph(task["cells"]))  # Alg. 6: no symmetrisation step
    with pytest.raises(ValueError, match="needs the rewards r and the goal"):
        graphs.build_graph(config, **{**task, "goal": None})
    with pytest.raises(ValueError, match="cells"):
        graphs.build_graph(
            GraphConfig(nodes="state", graph="distance", steps="one_step"), **{**task, "cells": None}
        )


def test_extract_pvfs_features_and_shapes(small_task):
    task = small_task
    S, A = task["n_states"], task["n_actions"]
    sa = pvf.extract_pvfs(PVFConfig(GraphConfig(epsilon=0.3), k=5), **task)
    assert sa.nodes == "state_action" and sa.vectors.shape == (S * A, 5) and sa.k == 5
    assert np.array_equal(sa.features, sa.vectors)
    assert sa.eigenvalues[0] == pytest.approx(0.0, abs=1e-12) and np.all(np.diff(sa.eigenvalues) >= 0)
    assert np.all(sa.vectors[:, 0] > 0)  # the trivial PVF, kept
    with pytest.raises(ValueError):
        sa.vectors[0, 0] = 1.0  # read-only
    state = pvf.extract_pvfs(
        PVFConfig(GraphConfig(nodes="state", graph="random_walk", steps="one_step"), k=4), **task
    )
    assert state.vectors.shape == (S, 4) and state.features.shape == (S * A, 4 * A)
    assert np.array_equal(state.features, pvf.block_basis(state.vectors, A))
    chung = pvf.extract_pvfs(
        PVFConfig(GraphConfig(epsilon=0.3, symmetrize="none"), operator="directed_normalized", k=5), **task
    )
    assert np.all(np.diff(chung.eigenvalues) >= 0) and chung.eigenvalues[0] == pytest.approx(0.0, abs=1e-10)
    walk = pvf.extract_pvfs(PVFConfig(GraphConfig(epsilon=0.3), operator="random_walk", k=4), **task)
    assert walk.eigenvalues[0] == pytest.approx(1.0) and np.all(np.diff(walk.eigenvalues) <= 0)
    with pytest.raises(ValueError, match="exceeds the number of graph nodes"):
        pvf.extract_pvfs(
            PVFConfig(GraphConfig(nodes="state", graph="random_walk", steps="one_step"), k=S + 1), **task
        )


def test_extract_pvfs_is_build_graph_then_pvfs_from_graph(small_task):
    task = small_task
    configs = [
        PVFConfig(GraphConfig(epsilon=0.3), k=5),
        PVFConfig(GraphConfig(epsilon=0.3, symmetrize="none"), operator="directed_normalized", k=5),
        PVFConfig(GraphConfig(nodes="state", graph="random_walk", steps="one_step"), k=4),
    ]
    for config in configs:
        whole = pvf.extract_pvfs(config, **task)
        W = graphs.build_graph(config.graph, **task)
        parts = pvf.pvfs_from_graph(W, config, task["n_actions"])
        for name in ("eigenvalues", "vectors", "features"):
            assert np.array_equal(getattr(whole, name), getattr(parts, name)), (config, name)
        assert whole.nodes == parts.nodes
    with pytest.raises(TypeError, match="PVFConfig"):
        pvf.pvfs_from_graph(np.eye(3), "normalized", 1)


def test_domain_pvfs_do_not_depend_on_the_goal_unless_it_is_absorbing(small_task):
    task = small_task
    ordinary = [pvf.extract_pvfs(PVFConfig(GraphConfig(), k=6), **{**task, "goal": g}) for g in (0, 11)]
    assert np.array_equal(
        ordinary[0].features, ordinary[1].features
    )  # spec A11, sec. 6.2 "always the same PVFs"
    absorbing = [
        pvf.extract_pvfs(PVFConfig(GraphConfig(goal_in_model="absorbing"), k=6), **{**task, "goal": g})
        for g in (0, 11)
    ]
    assert not np.allclose(absorbing[0].eigenvalues, absorbing[1].eigenvalues)


def test_block_basis_is_eq_5_2():
    rng = np.random.default_rng(26)
    S, A, k = 5, 3, 2
    phi = rng.standard_normal((S, k))
    weights = rng.standard_normal((k, A))  # w_j(a)
    features = pvf.block_basis(phi, A)
    Q = features @ weights.T.ravel()  # block a holds w(a)
    for s in range(S):
        for a in range(A):
            assert Q[s * A + a] == pytest.approx(phi[s] @ weights[:, a])
            row = features[s * A + a]
            assert np.array_equal(row[a * k : (a + 1) * k], phi[s]) and np.count_nonzero(row) == k
