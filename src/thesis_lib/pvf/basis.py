"""Proto-value functions: the smoothest eigenvectors of a graph operator (thesis 000, Ferrante 2007, sec.
3.2).

- :func:`smoothest_eigenvectors` -- the ``k`` eigenpairs at the smooth end of the spectrum (Table 3.1),
  ordered, with a deterministic sign (spec sec. 2.4);
- :func:`block_basis` -- state PVFs replicated per action, the state-action features of eq. 5.2
  (sec. 5.1.1);
- :class:`PVFConfig`, :class:`PVFBasis` and :func:`extract_pvfs` -- the representation-learning phase of
  RPI (Algorithm 5 steps 2-3) in the form of spec sec. 2.9: graph (:mod:`.graphs`) -> operator
  (:mod:`.laplacians`) -> eigenvectors -> LSPI features; :func:`pvfs_from_graph` is its second half,
  for a graph already built.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from thesis_lib.core.config import is_int, parameters_docstring, setting, validate
from thesis_lib.pvf.graphs import GraphConfig, build_graph
from thesis_lib.pvf.laplacians import OPERATORS, graph_operator

#: Seed of the fixed ARPACK start vector: the sparse solvers give the same answer on every call.
START_VECTOR_SEED = 2007

#: Relative tolerance of the symmetry test that picks the symmetric solvers.
SYMMETRY_RTOL = 1e-10

#: Entries within this relative distance of the largest ``|entry|`` tie for the sign rule.
SIGN_TIE_RTOL = 1e-8


def _is_symmetric(M) -> bool:
    if sp.issparse(M):
        scale = abs(M).max() if M.nnz else 0.0
        diff = abs(M - M.T)
        gap = diff.max() if diff.nnz else 0.0
    else:
        scale = np.abs(M).max(initial=0.0)
        gap = np.abs(M - M.T).max(initial=0.0)
    return bool(gap <= SYMMETRY_RTOL * max(1.0, scale))


def _orient(vectors: np.ndarray) -> np.ndarray:
    """Flip each column so that its largest-``|.|`` entry is positive (ties: the first such index) [R]."""
    magnitude = np.abs(vectors)
    top = magnitude.max(axis=0)
    first = np.argmax(magnitude >= top * (1.0 - SIGN_TIE_RTOL), axis=0)
    signs = np.sign(vectors[first, np.arange(vectors.shape[1])])
    signs[signs == 0] = 1.0
    return vectors * signs


def _real_vectors(vectors: np.ndarray) -> np.ndarray:
    """Real parts of (possibly complex) eigenvectors, each scaled to unit l2 norm."""
    real = np.real(vectors).astype(float)
    norms = np.linalg.norm(real, axis=0)
    flat = norms < 1e-12  # a purely imaginary vector: use its imaginary part
    if flat.any():
        real[:, flat] = np.imag(vectors[:, flat])
        norms[flat] = np.linalg.norm(real[:, flat], axis=0)
    return real / np.where(norms > 0, norms, 1.0)


#: Extra eigenpairs the sparse solver computes beyond ``k`` (then discards), see below.
EXTRA_LANCZOS_PAIRS = 4


def smoothest_eigenvectors(M, k: int, *, which: str = "smallest", sigma: float | None = None):
    """The ``k`` smoothest eigenpairs of the graph operator ``M`` (thesis 000 sec. 3.2.2; Table 3.1).

    Solvers: a dense symmetric ``M`` goes to ``scipy.linalg.eigh`` restricted to the wanted indices;
    a sparse symmetric one to ``scipy.sparse.linalg.eigsh`` (shift-invert around ``sigma`` for the
    smallest eigenvalues, ``which="LA"`` for the largest), started from a fixed vector so the result is
    deterministic; a non-symmetric one (the random walk ``P``) to ``scipy.linalg.eig`` /
    ``scipy.sparse.linalg.eigs``, keeping real parts (``P = D^{-1} W`` with a symmetric ``W`` has a
    real spectrum). A sparse ``M`` with ``k >= n - 1`` is solved densely.

    Parameters
    ----------
    M
        ``(n, n)`` operator, dense or ``scipy.sparse``.
    k
        Number of eigenpairs, ``1 <= k <= n``. The first (trivial) eigenvector is kept (spec sec. 2.4).
    which
        ``"smallest"`` (every Laplacian) or ``"largest"`` (``P``, ``A``, ``D^{-1/2} W D^{-1/2}``), as
        returned by :func:`~thesis_lib.pvf.laplacians.graph_operator`.
    sigma
        Shift of the sparse ``"smallest"`` solver. Default ``-1e-6 ||M||_inf``, just below 0, which
        assumes ``M`` positive semi-definite (true of every Laplacian); for another ``M`` give a
        ``sigma`` at most its smallest eigenvalue.

    Returns
    -------
    values : numpy.ndarray
        ``(k,)`` eigenvalues, ascending for ``"smallest"``, descending for ``"largest"``.
    vectors : numpy.ndarray
        ``(n, k)`` eigenvectors in the same order, unit l2 norm (orthonormal for a symmetric ``M``),
        each flipped so that its largest-``|.|`` entry is positive (ties: the first index) [R]. Within a
        repeated eigenvalue any orthonormal basis of the eigenspace may come out.
    """
    if which not in ("smallest", "largest"):
        raise ValueError(f"which must be 'smallest' or 'largest'; got {which!r}")
    sparse = sp.issparse(M)
    M = sp.csr_matrix(M, dtype=float) if sparse else np.asarray(M, dtype=float)
    if M.ndim != 2 or M.shape[0] != M.shape[1]:
        raise ValueError(f"M must be a square matrix, got shape {M.shape}")
    n = M.shape[0]
    if not is_int(k) or not 1 <= k <= n:
        raise ValueError(f"k must be an integer in [1, {n}], got {k!r}")
    if sparse and k >= n - 1:
        M, sparse = M.toarray(), False
    symmetric = _is_symmetric(M)
    if symmetric and not sparse:
        index = [0, k - 1] if which == "smallest" else [n - k, n - 1]
        values, vectors = scipy.linalg.eigh(M, subset_by_index=index, check_finite=False)
    elif symmetric:
        # Lanczos can miss one copy of a repeated eigenvalue (room modes that vanish on the doors come
        # in exact multiples); asking for a few more than k and keeping k closes that gap.
        v0 = np.random.default_rng(START_VECTOR_SEED).standard_normal(n)
        wanted = min(k + EXTRA_LANCZOS_PAIRS, n - 1)
        if which == "smallest":
            if sigma is None:
                sigma = -1e-6 * max(float(abs(M).sum(axis=1).max()), 1e-300)
            values, vectors = spla.eigsh(M.tocsc(), k=wanted, sigma=sigma, which="LM", v0=v0)
        else:
            values, vectors = spla.eigsh(M, k=wanted, which="LA", v0=v0)
    elif sparse:
        v0 = np.random.default_rng(START_VECTOR_SEED).standard_normal(n)
        values, vectors = spla.eigs(M, k=k, which="SR" if which == "smallest" else "LR", v0=v0)
        values, vectors = np.real(values), _real_vectors(vectors)
    else:
        values, vectors = scipy.linalg.eig(M, check_finite=False)
        values, vectors = np.real(values), _real_vectors(vectors)
    order = np.argsort(values if which == "smallest" else -values, kind="stable")[:k]
    return values[order], _orient(vectors[:, order])


def block_basis(phi: np.ndarray, n_actions: int) -> np.ndarray:
    """State PVFs as state-action features: ``phi(s, a) = e_a (x) [phi_1(s), ..., phi_k(s)]`` (eq. 5.2, sec.
    5.1.1).

    ``Q(s, a) = sum_j phi_j(s) w_j(a)``: one block of ``k`` weights per action, every block but the one
    of ``a`` zero.

    Parameters
    ----------
    phi
        ``(S, k)`` state PVFs.
    n_actions
        ``|A|``.

    Returns
    -------
    numpy.ndarray
        ``(S*A, k*A)``; row ``s*A + a`` holds ``phi[s]`` in columns ``a*k .. (a+1)*k - 1``.
    """
    phi = np.asarray(phi, dtype=float)
    if phi.ndim != 2:
        raise ValueError(f"phi must have shape (S, k), got {phi.shape}")
    if not is_int(n_actions) or n_actions < 1:
        raise ValueError(f"n_actions must be an integer >= 1, got {n_actions!r}")
    S, k = phi.shape
    out = np.zeros((S, n_actions, n_actions, k))
    for a in range(n_actions):
        out[:, a, a, :] = phi
    return out.reshape(S * n_actions, n_actions * k)


@dataclass(frozen=True)
class PVFConfig:
    """A PVF extraction (spec sec. 2.9): a graph, an operator of Table 3.1 and the number of PVFs.

    ``operator`` is a key of :data:`~thesis_lib.pvf.laplacians.OPERATORS`: ``"normalized"`` (the
    undirected normalized Laplacian of sec. 6.1), ``"directed_normalized"`` (sec. 6.1.2 exp. 6, 6.2,
    6.3), ``"combinatorial"``, ``"directed_combinatorial"`` or ``"random_walk"``. The undirected
    Laplacians need a symmetric graph (``graph.symmetrize != "none"``, or the distance graph). Bad
    values raise ``ValueError`` naming the field and what it allows; each field's provenance is
    listed below.
    """

    graph: GraphConfig = setting(
        GraphConfig(),
        "THESIS §5.3.3 (Alg. 13)",
        "the graph (a GraphConfig; its fields carry their own provenance)",
        instance=GraphConfig,
    )
    operator: str = setting(
        "normalized",
        "THESIS §6.1.1",
        'graph operator of Table 3.1 ("normalized graph Laplacian defined on '
        'undirected graphs"; secs. 6.2-6.3 use "directed_normalized")',
        choices=tuple(OPERATORS),
    )
    k: int = setting(
        24,
        "THESIS §6.1.1",
        "number of PVFs, the trivial one included (24; 3 or 6 in some experiments)",
        integer=True,
        low=1,
    )
    eta: float = setting(
        0.95,
        "REC A12",
        'teleport damping of the directed operators, in (0, 1] (sec. 3.1.1\'s example "such as 0.95")',
        low=0.0,
        low_open=True,
        high=1.0,
    )

    def __post_init__(self) -> None:
        validate(self)
        if (
            self.operator in ("normalized", "combinatorial")
            and self.graph.symmetrize == "none"
            and self.graph.graph != "distance"
        ):
            raise ValueError(
                f"operator={self.operator!r} is an undirected Laplacian and needs a symmetric "
                "graph: graph.symmetrize must be 'prod' or 'sum' (or use a directed operator)"
            )


PVFConfig.__doc__ = parameters_docstring(PVFConfig)


@dataclass(frozen=True, eq=False)
class PVFBasis:
    """The PVFs of one extraction; arrays are read-only.

    Attributes
    ----------
    eigenvalues
        ``(k,)`` eigenvalues of the operator, in the order of :func:`smoothest_eigenvectors`.
    vectors
        ``(n, k)`` PVFs on the graph's nodes (``n = |S|`` or ``|S||A|``, node ``s*A + a``).
    features
        ``(|S||A|, K)`` LSPI features, row ``s*A + a``: :func:`block_basis` of ``vectors`` for a state
        graph (``K = k|A|``), ``vectors`` itself for a state-action graph (``K = k``).
    nodes
        ``"state"`` or ``"state_action"``.
    """

    eigenvalues: np.ndarray
    vectors: np.ndarray
    features: np.ndarray
    nodes: str

    def __post_init__(self) -> None:
        for name in ("eigenvalues", "vectors", "features"):
            value = np.array(getattr(self, name), dtype=float)
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def k(self) -> int:
        return self.vectors.shape[1]


def extract_pvfs(
    config: PVFConfig,
    *,
    n_states: int,
    n_actions: int,
    s=None,
    a=None,
    s_next=None,
    r=None,
    goal: int | None = None,
    cells=None,
    gamma: float = 0.9,
) -> PVFBasis:
    """ExtractPVFs (spec sec. 2.9): RPI's representation-learning phase (thesis 000 Algorithm 5 steps 2-3).

    Builds the graph (:func:`~thesis_lib.pvf.graphs.build_graph`), its operator
    (:func:`~thesis_lib.pvf.laplacians.graph_operator`) and the ``k`` smoothest
    eigenvectors (:func:`smoothest_eigenvectors`), then the LSPI features (eq. 5.1 for state-action
    graphs, the block basis of eq. 5.2 for state graphs, sec. 5.1.1).

    Parameters
    ----------
    config
        The :class:`PVFConfig`.
    n_states, n_actions, s, a, s_next, r, goal, cells, gamma
        As in :func:`~thesis_lib.pvf.graphs.build_graph`.

    Returns
    -------
    PVFBasis
    """
    if not isinstance(config, PVFConfig):
        raise TypeError(f"config must be a PVFConfig, got {type(config).__name__}")
    W = build_graph(
        config.graph,
        n_states=n_states,
        n_actions=n_actions,
        s=s,
        a=a,
        s_next=s_next,
        r=r,
        goal=goal,
        cells=cells,
        gamma=gamma,
    )
    return pvfs_from_graph(W, config, n_actions)


def pvfs_from_graph(W, config: PVFConfig, n_actions: int) -> PVFBasis:
    """The second half of :func:`extract_pvfs`: operator, smoothest eigenvectors and LSPI features of a
    graph ``W`` already built (e.g. one graph under several symmetrisations or operators).

    Parameters
    ----------
    W
        ``(n, n)`` weight matrix of ``config.graph`` (:func:`~thesis_lib.pvf.graphs.build_graph`),
        ``n = |S|`` or ``|S||A|``.
    config
        The :class:`PVFConfig`; of its graph only ``nodes`` is read here.
    n_actions
        ``|A|``, for the block basis of a state graph.

    Returns
    -------
    PVFBasis
    """
    if not isinstance(config, PVFConfig):
        raise TypeError(f"config must be a PVFConfig, got {type(config).__name__}")
    if config.k > W.shape[0]:
        raise ValueError(f"k = {config.k} exceeds the number of graph nodes ({W.shape[0]})")
    operator, which = graph_operator(W, config.operator, eta=config.eta)
    values, vectors = smoothest_eigenvectors(operator, config.k, which=which)
    features = block_basis(vectors, n_actions) if config.graph.nodes == "state" else vectors
    return PVFBasis(eigenvalues=values, vectors=vectors, features=features, nodes=config.graph.nodes)
