"""Graph Laplacians and random walks: thesis 000 (Ferrante 2007), sec. 3.1.1 and 3.2.5 (spec sec. 2.3, 2.6).

- :func:`degrees`, :func:`combinatorial_laplacian` (Defs 3 and 5, ``L = D - W``) and
  :func:`normalized_laplacian` (Defs 4 and 6, ``I - D^{-1/2} W D^{-1/2}``);
- :func:`random_walk_matrix` (``P = D^{-1} W``), :func:`teleport` (``eta P + (1 - eta) 11^T / n``) and
  :func:`perron_vector` (Algorithm 4, PowerIteration, with its loop condition fixed);
- the directed Laplacians of Chung: :func:`directed_combinatorial_laplacian` (eq. 3.5) and
  :func:`directed_normalized_laplacian` (eq. 3.6, with the transpose the thesis drops, spec A27);
- :func:`graph_operator`: the operators of Table 3.1 and which end of their spectrum is "smoothest".

The undirected functions accept a dense array or a ``scipy.sparse`` matrix and return the same kind;
the directed ones work on dense arrays (their operators are dense after teleporting). Degrees are row
sums, which equal the column sums of the definitions (``d_v = sum_u w_uv``) for a symmetric ``W``.
Weights must be non-negative.
"""

from __future__ import annotations

import numbers

import numpy as np
import scipy.sparse as sp

from thesis_lib.core.config import is_int

#: The operators of Table 3.1 (thesis 000 sec. 3.2.6) and where their smoothest eigenvectors are:
#: the smallest eigenvalues for every Laplacian (the table's "largest" for the undirected normalized
#: Laplacian holds only for its misprinted formula ``D^{-1/2} A D^{-1/2}``, which has the same
#: eigenvectors: spec A26), the largest for the random walk ``P``.
OPERATORS: dict[str, str] = {
    "normalized": "smallest",
    "combinatorial": "smallest",
    "random_walk": "largest",
    "directed_normalized": "smallest",
    "directed_combinatorial": "smallest",
}


def _weights(W, name: str = "W"):
    """``W`` as a float ndarray or CSR matrix, checked square and non-negative."""
    W = sp.csr_matrix(W, dtype=float) if sp.issparse(W) else np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[0] != W.shape[1]:
        raise ValueError(f"{name} must be a square matrix, got shape {W.shape}")
    values = W.data if sp.issparse(W) else W
    if values.size and (not np.isfinite(values).all() or values.min() < 0):
        raise ValueError(f"{name} must have finite, non-negative entries")
    return W


def _dense_stochastic(P, name: str = "P") -> np.ndarray:
    P = _weights(P, name)
    P = P.toarray() if sp.issparse(P) else P
    if not np.allclose(P.sum(axis=1), 1.0, rtol=0.0, atol=1e-8):
        raise ValueError(f"{name} must be row-stochastic (every row summing to 1)")
    return P


def _is_exactly_symmetric(W) -> bool:
    if sp.issparse(W):
        return (W != W.T).nnz == 0
    return bool(np.array_equal(W, W.T))


def degrees(W) -> np.ndarray:
    """The degrees ``d_v = sum_u w_uv`` (thesis 000 sec. 3.1.1) as the row sums of ``W``.

    Parameters
    ----------
    W
        ``(n, n)`` non-negative weights, dense or sparse.

    Returns
    -------
    numpy.ndarray
        ``(n,)`` degrees (the out-degrees of a directed graph).
    """
    W = _weights(W)
    return np.asarray(W.sum(axis=1)).ravel()


def combinatorial_laplacian(W):
    """The combinatorial Laplacian ``L = D - W`` (thesis 000 Defs 3 and 5, sec. 3.1.1).

    ``L(u, v) = d_v - w(u, v)`` on the diagonal and ``-w(u, v)`` off it.

    Parameters
    ----------
    W
        ``(n, n)`` non-negative weights, dense or sparse.

    Returns
    -------
    numpy.ndarray or scipy.sparse.csr_matrix
        ``(n, n)``, the same kind as ``W``.
    """
    W = _weights(W)
    d = degrees(W)
    if sp.issparse(W):
        return (sp.diags(d) - W).tocsr()
    L = -W
    L[np.diag_indices(len(d))] += d
    return L


def normalized_laplacian(W):
    """The normalized Laplacian ``I - D^{-1/2} W D^{-1/2}`` (thesis 000 Defs 4 and 6, sec. 3.1.1).

    Def. 6 entrywise: ``1 - w(v, v)/d_v`` on the diagonal when ``d_v != 0``, ``-w(u, v)/sqrt(d_u d_v)``
    between adjacent vertices, and 0 otherwise, so an isolated vertex (``d_v = 0``) has a zero row.
    (Sec. 3.2.2 prints "I - D^{-1/2} L D^{-1/2}", a misprint for ``D^{-1/2} L D^{-1/2}``: spec sec. 2.4.)

    Parameters
    ----------
    W
        ``(n, n)`` non-negative weights, dense or sparse; symmetric for the undirected operator.

    Returns
    -------
    numpy.ndarray or scipy.sparse.csr_matrix
        ``(n, n)``, the same kind as ``W``; exactly symmetric when ``W`` is.
    """
    W = _weights(W)
    d = degrees(W)
    connected = d > 0
    inv_sqrt = np.zeros_like(d)
    inv_sqrt[connected] = 1.0 / np.sqrt(d[connected])
    if sp.issparse(W):
        scaling = sp.diags(inv_sqrt)
        L = (sp.diags(connected.astype(float)) - scaling @ W @ scaling).tocsr()
    else:
        L = -(inv_sqrt[:, None] * W * inv_sqrt[None, :])
        L[np.diag_indices(len(d))] += connected
    if _is_exactly_symmetric(W):
        L = (L + L.T) * 0.5  # remove the rounding asymmetry of the two-sided scaling
        L = L.tocsr() if sp.issparse(L) else L
    return L


def random_walk_matrix(W):
    """The random walk ``P = D^{-1} W``, ``P(u, v) = w(u, v)/d_u`` (thesis 000 sec. 3.1.1).

    A vertex with zero degree gets a self-loop [R], so that ``P`` is row-stochastic (as the empty
    rows of the estimated model, spec A11).

    Parameters
    ----------
    W
        ``(n, n)`` non-negative weights, dense or sparse.

    Returns
    -------
    numpy.ndarray or scipy.sparse.csr_matrix
        ``(n, n)`` row-stochastic, the same kind as ``W``.
    """
    W = _weights(W)
    d = degrees(W)
    isolated = d == 0
    inv = np.where(isolated, 0.0, 1.0 / np.where(isolated, 1.0, d))
    if sp.issparse(W):
        return (sp.diags(inv) @ W + sp.diags(isolated.astype(float))).tocsr()
    P = inv[:, None] * W
    P[np.diag_indices(len(d))] += isolated
    return P


def teleport(P, eta: float = 0.95) -> np.ndarray:
    """Teleporting: ``P_tel = eta P + (1 - eta) 11^T / n`` (thesis 000 sec. 3.2.5, J&M step 2).

    The row-stochastic form [R] (spec A12); sec. 3.1.1's ``(1 - d) E/n + d M^T`` is the same matrix in
    PageRank's column convention. The result is irreducible and aperiodic for ``eta < 1``.

    Parameters
    ----------
    P
        ``(n, n)`` row-stochastic matrix, dense or sparse.
    eta
        Damping factor in (0, 1]; "high, such as 0.95" (sec. 3.1.1) [R: 0.95]. ``eta = 1`` returns ``P``.

    Returns
    -------
    numpy.ndarray
        ``(n, n)`` dense row-stochastic matrix.
    """
    if not (isinstance(eta, numbers.Real) and 0.0 < eta <= 1.0):
        raise ValueError(f"eta must lie in (0, 1], got {eta!r}")
    P = _dense_stochastic(P)
    if eta == 1.0:
        return P.copy()
    return eta * P + (1.0 - eta) / len(P)


def perron_vector(P, *, tol: float = 1e-12, max_iter: int = 100_000) -> np.ndarray:
    """The left Perron vector ``psi = psi P``, ``sum(psi) = 1``: Algorithm 4, PowerIteration (thesis 000 sec.
    3.1.1).

    As printed, Alg. 4 loops *while* the change is below the tolerance and compares ``P`` where it
    means ``psi`` (spec A27); implemented: start from the uniform distribution and iterate
    ``psi <- psi P`` until ``||psi_new - psi||_1 < tol`` [R: 1e-12].

    Parameters
    ----------
    P
        ``(n, n)`` row-stochastic matrix, dense or sparse; the iteration converges when ``P`` is
        irreducible and aperiodic (e.g. after :func:`teleport`).
    tol
        The l1 tolerance.
    max_iter
        The iteration cap [R: 1e5].

    Returns
    -------
    numpy.ndarray
        ``(n,)`` stationary distribution.

    Raises
    ------
    RuntimeError
        When the iteration has not converged after ``max_iter`` steps (a periodic or slowly mixing
        chain: teleport it first).
    """
    if not tol > 0 or not is_int(max_iter) or max_iter < 1:
        raise ValueError(f"need tol > 0 and an integer max_iter >= 1, got {tol!r}, {max_iter!r}")
    if sp.issparse(P):
        P = _weights(P, "P")
        if not np.allclose(np.asarray(P.sum(axis=1)).ravel(), 1.0, rtol=0.0, atol=1e-8):
            raise ValueError("P must be row-stochastic (every row summing to 1)")
        step = P.T.tocsr().dot
    else:
        P = _dense_stochastic(P)
        PT = np.ascontiguousarray(P.T)
        step = PT.dot
    n = P.shape[0]
    psi = np.full(n, 1.0 / n)
    for _ in range(max_iter):
        new = step(psi)
        new /= new.sum()
        if np.abs(new - psi).sum() < tol:
            return new
        psi = new
    raise RuntimeError(
        f"power iteration did not reach the l1 tolerance {tol} in {max_iter} iterations; "
        "is P irreducible and aperiodic? (teleport it)"
    )


def _check_psi(psi, n: int, *, positive: bool) -> np.ndarray:
    psi = np.asarray(psi, dtype=float)
    if psi.shape != (n,):
        raise ValueError(f"psi must have shape ({n},), got {psi.shape}")
    if not np.isfinite(psi).all() or psi.min() < 0 or (positive and psi.min() <= 0):
        kind = "positive" if positive else "non-negative"
        raise ValueError(
            f"psi must be {kind} (a stationary distribution{'; teleport P' if positive else ''})"
        )
    return psi


def directed_combinatorial_laplacian(P, psi) -> np.ndarray:
    """Chung's directed combinatorial Laplacian ``L = Psi - (Psi P + P^T Psi)/2`` (thesis 000 eq. 3.5).

    Parameters
    ----------
    P
        ``(n, n)`` row-stochastic random walk of the directed graph (e.g. teleported).
    psi
        ``(n,)`` its Perron vector (:func:`perron_vector`), ``Psi = diag(psi)``.

    Returns
    -------
    numpy.ndarray
        ``(n, n)`` dense, exactly symmetric.
    """
    P = _dense_stochastic(P)
    psi = _check_psi(psi, len(P), positive=False)
    M = psi[:, None] * P
    L = -(M + M.T) * 0.5
    L[np.diag_indices(len(P))] += psi
    return L


def directed_normalized_laplacian(P, psi) -> np.ndarray:
    """Chung's directed normalized Laplacian (thesis 000 eq. 3.6, sec. 3.1.1 and 5.3.4).

    ``L = I - (Psi^{1/2} P Psi^{-1/2} + Psi^{-1/2} P^T Psi^{1/2}) / 2``. The thesis prints the second
    term without the transpose, which would make ``L`` asymmetric; Chung's definition has it (spec A27).
    For a symmetric ``W`` and ``P = D^{-1} W`` without teleporting, ``psi = d / sum(d)`` and this is
    the undirected :func:`normalized_laplacian` (spec sec. 2.9).

    Parameters
    ----------
    P
        ``(n, n)`` row-stochastic random walk (teleported, so that ``psi > 0``: spec A12).
    psi
        ``(n,)`` its Perron vector, positive.

    Returns
    -------
    numpy.ndarray
        ``(n, n)`` dense, exactly symmetric.
    """
    P = _dense_stochastic(P)
    psi = _check_psi(psi, len(P), positive=True)
    root = np.sqrt(psi)
    M = root[:, None] * P / root[None, :]  # Psi^{1/2} P Psi^{-1/2}; its transpose is the second term
    L = -(M + M.T) * 0.5
    L[np.diag_indices(len(P))] += 1.0
    return L


def graph_operator(W, kind: str, *, eta: float = 0.95):
    """The graph operator ``kind`` of Table 3.1 (thesis 000 sec. 3.2.6) on the weights ``W``.

    - ``"normalized"``: ``I - D^{-1/2} W D^{-1/2}`` (:func:`normalized_laplacian`);
    - ``"combinatorial"``: ``D - W`` (:func:`combinatorial_laplacian`);
    - ``"random_walk"``: ``P = D^{-1} W`` (:func:`random_walk_matrix`; not symmetric in general);
    - ``"directed_normalized"`` / ``"directed_combinatorial"``: ``P = D^{-1} W``, teleported with ``eta``
      (spec A12: applied before both the Perron vector and the Laplacian), ``psi`` by power iteration
      (Alg. 4), then eq. 3.6 / eq. 3.5 (the steps of J&M, sec. 3.2.5; spec sec. 2.6, 2.9).

    Parameters
    ----------
    W
        ``(n, n)`` non-negative weights, dense or sparse (the directed operators are returned dense).
    kind
        A key of :data:`OPERATORS`.
    eta
        Teleport damping of the directed operators, in (0, 1] [R: 0.95].

    Returns
    -------
    operator : numpy.ndarray or scipy.sparse.csr_matrix
        The ``(n, n)`` operator; symmetric except for ``"random_walk"``.
    which : str
        ``"smallest"`` or ``"largest"``: the end of the spectrum holding the smoothest eigenvectors
        (Table 3.1 with the A26 correction).
    """
    if kind not in OPERATORS:
        raise ValueError(f"kind must be one of {', '.join(map(repr, OPERATORS))}; got {kind!r}")
    if kind == "normalized":
        return normalized_laplacian(W), OPERATORS[kind]
    if kind == "combinatorial":
        return combinatorial_laplacian(W), OPERATORS[kind]
    P = random_walk_matrix(W)
    if kind == "random_walk":
        return P, OPERATORS[kind]
    P = teleport(P, eta)
    psi = perron_vector(P)
    if kind == "directed_normalized":
        return directed_normalized_laplacian(P, psi), OPERATORS[kind]
    return directed_combinatorial_laplacian(P, psi), OPERATORS[kind]
