"""Tree-based regressors for fitted Q iteration and their kernels (thesis 002, sec. 3.3).

A regression tree partitions the input space and predicts, in each region, the mean target of the
training samples that fall in it; a tree ensemble averages its trees. Both are kernel smoothers
(eq. 3.2) with the kernel of eq. 3.4,

    k_X(x_i, z) = mean over trees of 1{x_i in S(z)} / |{x in X : x in S(z)}|,

whose weights are non-negative and sum to one (eq. 3.3). FQI with such a regressor converges when the
kernel is the same at every iteration, that is when the tree structure does not depend on the targets and
is kept (Ernst, Geurts and Wehenkel, "Tree-based batch mode reinforcement learning", JMLR 6, 2005).

Implemented here:

- :class:`KDTreeRegressor`, the kd-tree of sec. 3.3 (not in scikit-learn): cut-directions cycle through the
  inputs, cut-points are local medians; deterministic and blind to the targets;
- :class:`FrozenTotallyRandomizedTrees`, totally randomized trees (extra-trees with ``K = 1``) grown once on
  random targets and then only re-averaged, so that their structure is fixed across FQI iterations (the
  scikit-learn ``ExtraTreesRegressor(max_features=1)`` stops at nodes with constant targets, so it is not
  output-independent: spec item 11);
- :func:`ensemble_kernel`, the kernel matrix of eq. 3.4 of any of these models or of a scikit-learn tree or
  forest;
- :func:`make_regressor`, the five regressor families compared in sec. 3.3, and :data:`CONVERGENT`, which of
  them keep a fixed kernel across FQI iterations;
- :func:`predict`, a regressor's predictions, a scikit-learn forest's summed tree by tree without the per-call
  overhead that dominates its ``predict`` on the few thousand rows of one decision.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from numbers import Integral

import numpy as np
from scipy import sparse
from sklearn.base import BaseEstimator, RegressorMixin
from sklearn.ensemble import ExtraTreesRegressor, RandomForestRegressor
from sklearn.tree import DecisionTreeRegressor
from sklearn.utils import check_random_state
from sklearn.utils.validation import check_array, check_is_fitted, check_X_y

#: For each regressor family of :func:`make_regressor`, whether its kernel (eq. 3.4) stays fixed across FQI
#: iterations, the condition under which FQI converges (thesis 002, sec. 3.3). ``"totally-randomized"``
#: qualifies only when one fitted instance is refitted at every iteration (or every iteration uses the same
#: ``random_state``), so that its structure is not redrawn.
CONVERGENT: dict[str, bool] = {
    "cart": False,
    "bagging": False,
    "extra-trees": False,
    "totally-randomized": True,
    "kd-tree": True,
}


def _check_int(name: str, value: object, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, Integral) or value < minimum:
        raise ValueError(f"{name} must be an int >= {minimum}, got {value!r}")


def _fingerprint(X: np.ndarray) -> tuple[tuple[int, ...], str]:
    """The shape of ``X`` and a digest of its bytes: equal fingerprints mean equal inputs."""
    digest = hashlib.blake2b(np.ascontiguousarray(X).data, digest_size=16).hexdigest()
    return X.shape, digest


class _LeafMeanRegressor(RegressorMixin, BaseEstimator):
    """A partition of the inputs that ignores the targets, predicting leaf means (eq. 3.4).

    Subclasses grow the partition in ``_grow(X)``, which must set ``_train_leaves`` (``(n, n_trees)``
    leaf ids, unique across trees, of the training inputs) and ``_n_leaf_ids``, and map queries to the
    same ids in ``_global_leaves``. ``fit`` grows the partition only when the inputs or the
    hyper-parameters differ from those it was grown for; otherwise it only recomputes the leaf means.
    """

    def fit(self, X, y) -> _LeafMeanRegressor:
        """Fit the leaf means to ``y``; the structure is regrown only when ``X`` or a hyper-parameter changed.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)
            Training inputs.
        y : array-like of shape (n_samples,)
            Training targets.

        Returns
        -------
        self
        """
        self._check_hyperparameters()
        X, y = check_X_y(X, y, dtype=np.float64, y_numeric=True)
        key = (_fingerprint(X), self.get_params())
        if getattr(self, "_structure_key", None) != key:
            self._grow(X)
            self.n_features_in_ = X.shape[1]
            self._structure_key = key
        leaves = self._train_leaves.ravel()
        counts = np.bincount(leaves, minlength=self._n_leaf_ids)
        sums = np.bincount(
            leaves, weights=np.repeat(y, self._train_leaves.shape[1]), minlength=self._n_leaf_ids
        )
        self.leaf_values_ = np.divide(sums, counts, out=np.full(self._n_leaf_ids, np.nan), where=counts > 0)
        return self

    def predict(self, X) -> np.ndarray:
        """The average over trees of the mean training target of the leaf each row of ``X`` falls in.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)

        Returns
        -------
        ndarray of shape (n_samples,)
        """
        leaves = self._global_leaves(self._check_query(X))
        return self.leaf_values_[leaves].mean(axis=1)

    def _check_query(self, X) -> np.ndarray:
        check_is_fitted(self, "leaf_values_")
        X = check_array(X, dtype=np.float64)
        if X.shape[1] != self.n_features_in_:
            raise ValueError(
                f"X has {X.shape[1]} features, but {type(self).__name__} is expecting "
                f"{self.n_features_in_} features as input"
            )
        return X


@dataclass(frozen=True, eq=False)
class _KDStructure:
    """A binary tree in flat arrays (node 0 is the root; leaves have ``feature == -1``)."""

    feature: np.ndarray
    threshold: np.ndarray
    children_left: np.ndarray
    children_right: np.ndarray
    n_node_samples: np.ndarray
    train_leaf: np.ndarray


def _grow_kd_tree(X: np.ndarray, min_samples_split: int) -> _KDStructure:
    """Grow a kd-tree level by level, every node of a level in one vectorised step.

    Each level keeps its nodes' samples in one index array, node after node; sorting it by (node, value on
    the node's cut-direction) puts every left child just before its right sibling, so the next level's
    array is the sorted one without the samples of the nodes that became leaves.
    """
    n, d = X.shape
    levels: list[tuple[np.ndarray, ...]] = []
    train_leaf = np.empty(n, dtype=np.intp)
    samples = np.arange(n)
    sizes = np.array([n])
    first_direction = np.array([0])
    base = 0
    while len(sizes):
        k = len(sizes)
        ids = base + np.arange(k)
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        node_of = np.repeat(np.arange(k), sizes)
        Xs = X[samples]
        varying = np.maximum.reduceat(Xs, starts, axis=0) > np.minimum.reduceat(Xs, starts, axis=0)
        directions = (first_direction[:, None] + np.arange(d)) % d
        varying = varying[np.arange(k)[:, None], directions]
        split = varying.any(axis=1) & (sizes >= min_samples_split)
        feature = np.where(split, directions[np.arange(k), varying.argmax(axis=1)], -1)
        leaf_rows = ~split[node_of]
        train_leaf[samples[leaf_rows]] = ids[node_of[leaf_rows]]

        values = Xs[np.arange(len(samples)), np.maximum(feature, 0)[node_of]]
        order = np.lexsort((values, node_of))
        values, samples = values[order], samples[order]
        median = (values[starts + (sizes - 1) // 2] + values[starts + sizes // 2]) / 2
        below_median = np.add.reduceat(values < median[node_of], starts)
        ties_at_max = median >= values[starts + sizes - 1]
        threshold = np.where(ties_at_max, values[starts + np.maximum(below_median, 1) - 1], median)
        n_left = np.add.reduceat(values <= threshold[node_of], starts)

        rank = np.cumsum(split) - 1
        left = np.where(split, base + k + 2 * rank, -1)
        levels.append(
            (feature, np.where(split, threshold, np.nan), left, np.where(split, left + 1, -1), sizes)
        )
        samples = samples[split[node_of]]
        sizes = np.column_stack([n_left[split], sizes[split] - n_left[split]]).ravel()
        first_direction = np.repeat((feature[split] + 1) % d, 2)
        base += k
    columns = [np.concatenate(column) for column in zip(*levels)]
    return _KDStructure(*columns, train_leaf=train_leaf)


class KDTreeRegressor(_LeafMeanRegressor):
    """The kd-tree regressor of thesis 002, sec. 3.3 (Ernst et al. 2005).

    Top-down induction in which the cut-direction of a node is the input after its parent's (the root cuts
    input 0) and the cut-point is the local median, so both halves have (nearly) the same number of
    samples; a node splits into ``[x_i <= v]`` and ``[x_i > v]``. The structure is deterministic and does
    not depend on the targets, so FQI with a kd-tree converges (sec. 3.3, "Convergence of tree-based
    methods"). A leaf predicts the mean target of its training samples (eq. 3.4).

    Parameters
    ----------
    min_samples_split : int, default=2
        A node with fewer samples is a leaf (``nmin`` of Ernst et al.). A node whose samples are constant on
        its cut-direction tries the next inputs in turn, and is a leaf when all inputs are constant.

    Attributes
    ----------
    feature_, threshold_ : ndarray of shape (n_nodes,)
        Cut-direction and cut-point of each node (``-1`` and NaN at leaves). The cut-point is the median
        of the node's values; when ties put all of them at or below the median, it is the largest value
        below the median, so that both children are non-empty.
    children_left_, children_right_ : ndarray of shape (n_nodes,)
        Child node ids (``-1`` at leaves).
    n_node_samples_ : ndarray of shape (n_nodes,)
        Number of training samples in each node.
    leaf_values_ : ndarray of shape (n_nodes,)
        Mean training target of each leaf (NaN at internal nodes).

    Notes
    -----
    Refitting on the same inputs keeps the structure and only recomputes the leaf means.
    """

    def __init__(self, min_samples_split: int = 2):
        self.min_samples_split = min_samples_split

    def _check_hyperparameters(self) -> None:
        _check_int("min_samples_split", self.min_samples_split, 2)

    def _grow(self, X: np.ndarray) -> None:
        tree = _grow_kd_tree(X, self.min_samples_split)
        self.feature_ = tree.feature
        self.threshold_ = tree.threshold
        self.children_left_ = tree.children_left
        self.children_right_ = tree.children_right
        self.n_node_samples_ = tree.n_node_samples
        self._train_leaves = tree.train_leaf[:, None]
        self._n_leaf_ids = len(tree.feature)

    def apply(self, X) -> np.ndarray:
        """The id of the leaf each row of ``X`` falls in.

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)

        Returns
        -------
        ndarray of shape (n_samples,)
        """
        X = self._check_query(X)
        node = np.zeros(len(X), dtype=np.intp)
        active = np.flatnonzero(self.feature_[node] >= 0)
        while len(active):
            at = node[active]
            goes_left = X[active, self.feature_[at]] <= self.threshold_[at]
            node[active] = np.where(goes_left, self.children_left_[at], self.children_right_[at])
            active = active[self.feature_[node[active]] >= 0]
        return node

    def _global_leaves(self, X: np.ndarray) -> np.ndarray:
        return self.apply(X)[:, None]


class FrozenTotallyRandomizedTrees(_LeafMeanRegressor):
    """Totally randomized trees with a frozen structure (thesis 002, sec. 3.3; Ernst et al. 2005).

    Extra-trees with ``K = 1``: each node draws one input and a uniform cut-point, so the structure does
    not depend on the targets. It is grown once, by a scikit-learn ``ExtraTreesRegressor(max_features=1,
    bootstrap=False)`` fitted to i.i.d. uniform targets drawn from ``random_state`` (continuous targets, so
    no node stops for constant outputs; a node stops only below ``min_samples_split`` samples or on constant
    inputs). Later fits on the same inputs only re-average the targets in the stored leaves, which keeps the
    kernel of eq. 3.4 fixed across FQI iterations: the convergent variant of sec. 3.3.

    Parameters
    ----------
    n_estimators : int, default=50
        Number of trees ``M``.
    min_samples_split : int, default=2
        ``nmin``: a node with fewer samples is a leaf.
    random_state : None, int or numpy.random.RandomState, default=None
        Draws the random targets and the trees; an int gives the same structure at every growth.
    n_jobs : int or None, default=1
        Parallel jobs used to grow the trees (the structure does not depend on it).

    Attributes
    ----------
    estimator_ : sklearn.ensemble.ExtraTreesRegressor
        The forest holding the frozen structure (its own leaf values are those of the random targets).
    leaf_values_ : ndarray
        Mean training target of every node, the trees' nodes numbered one after the other.

    Notes
    -----
    ``fit`` regrows the structure only when the inputs (same shape and byte digest) or the
    hyper-parameters differ from those it was grown for.
    """

    def __init__(
        self, n_estimators: int = 50, min_samples_split: int = 2, random_state=None, n_jobs: int | None = 1
    ):
        self.n_estimators = n_estimators
        self.min_samples_split = min_samples_split
        self.random_state = random_state
        self.n_jobs = n_jobs

    def _check_hyperparameters(self) -> None:
        _check_int("n_estimators", self.n_estimators, 1)
        _check_int("min_samples_split", self.min_samples_split, 2)
        if self.n_jobs is not None and (
            isinstance(self.n_jobs, bool) or not isinstance(self.n_jobs, Integral) or self.n_jobs == 0
        ):
            raise ValueError(f"n_jobs must be None or a non-zero int, got {self.n_jobs!r}")
        check_random_state(self.random_state)

    def _grow(self, X: np.ndarray) -> None:
        rng = check_random_state(self.random_state)
        random_targets = rng.uniform(size=len(X))
        self.estimator_ = ExtraTreesRegressor(
            n_estimators=self.n_estimators,
            max_features=1,
            bootstrap=False,
            min_samples_split=self.min_samples_split,
            random_state=rng,
            n_jobs=self.n_jobs,
        ).fit(X, random_targets)
        node_counts = [tree.tree_.node_count for tree in self.estimator_.estimators_]
        self._offsets = np.concatenate([[0], np.cumsum(node_counts)[:-1]])
        self._n_leaf_ids = int(np.sum(node_counts))
        self._train_leaves = self.estimator_.apply(X) + self._offsets

    def apply(self, X) -> np.ndarray:
        """The leaf id, in each tree, of each row of ``X`` (as ``ExtraTreesRegressor.apply``).

        Parameters
        ----------
        X : array-like of shape (n_samples, n_features)

        Returns
        -------
        ndarray of shape (n_samples, n_estimators)
        """
        X = self._check_query(X)
        return self.estimator_.apply(X)

    def _global_leaves(self, X: np.ndarray) -> np.ndarray:
        return self.apply(X) + self._offsets


_KERNEL_MODELS = (
    DecisionTreeRegressor,
    ExtraTreesRegressor,
    RandomForestRegressor,
    KDTreeRegressor,
    FrozenTotallyRandomizedTrees,
)


def _sample_weights(model, n_train: int, n_trees: int) -> np.ndarray:
    """``(n_train, n_trees)`` weight of each training sample in each tree: its bootstrap count, or 1."""
    if not getattr(model, "bootstrap", False):
        return np.ones((n_train, n_trees))
    counts = [np.bincount(drawn, minlength=n_train) for drawn in model.estimators_samples_]
    if any(len(c) != n_train for c in counts):
        raise ValueError(
            "X_train has fewer rows than the model's training set: pass the inputs it was fitted on"
        )
    return np.column_stack(counts).astype(float)


def ensemble_kernel(model, X_train, Z) -> sparse.csr_matrix:
    """The kernel matrix of a fitted tree or tree ensemble (thesis 002, eqs. 3.2-3.4).

    ``K[z, i] = (1/M) sum_m w_mi 1{x_i in S_m(z)} / sum_j w_mj 1{x_j in S_m(z)}`` over the ``M`` trees,
    where ``S_m(z)`` is the leaf of tree ``m`` holding ``z`` and ``w_mi`` is 1, or, for a bootstrap forest
    (``bootstrap=True``, e.g. tree bagging), the number of times ``x_i`` was drawn into tree ``m``'s replica,
    the sample weight scikit-learn grows that tree with. Then every row sums to 1 (eq. 3.3, claim C12) and
    ``K @ y_train == model.predict(Z)`` for a model fitted on ``(X_train, y_train)``.

    Parameters
    ----------
    model : DecisionTreeRegressor, ExtraTreesRegressor, RandomForestRegressor, KDTreeRegressor or \
            FrozenTotallyRandomizedTrees
        A fitted model.
    X_train : array-like of shape (n_train, n_features)
        The inputs the model was fitted on.
    Z : array-like of shape (n_query, n_features)
        Query points.

    Returns
    -------
    scipy.sparse.csr_matrix of shape (n_query, n_train)

    Raises
    ------
    TypeError
        For a model of another kind.
    ValueError
        When a query falls in a leaf that holds no (weighted) sample of ``X_train``, which means ``X_train``
        is not the model's training set.
    """
    if not isinstance(model, _KERNEL_MODELS):
        names = ", ".join(cls.__name__ for cls in _KERNEL_MODELS)
        raise TypeError(f"ensemble_kernel supports {names}; got {type(model).__name__}")
    check_is_fitted(model)
    X_train = check_array(X_train, dtype=np.float64)
    Z = check_array(Z, dtype=np.float64)
    train, query = (np.asarray(model.apply(A)).reshape(len(A), -1) for A in (X_train, Z))
    n_trees = train.shape[1]
    ids_per_tree = int(max(train.max(), query.max())) + 1
    offsets = ids_per_tree * np.arange(n_trees)
    train, query = train + offsets, query + offsets
    weights = _sample_weights(model, len(X_train), n_trees)
    leaf_weight = np.bincount(train.ravel(), weights=weights.ravel(), minlength=ids_per_tree * n_trees)[query]
    if np.any(leaf_weight == 0):
        raise ValueError(
            "a query falls in a leaf holding no sample of X_train: pass the inputs the model was fitted on"
        )
    n_ids = ids_per_tree * n_trees
    to_leaves = sparse.csr_matrix(
        ((1.0 / (n_trees * leaf_weight)).ravel(), (np.repeat(np.arange(len(Z)), n_trees), query.ravel())),
        shape=(len(Z), n_ids),
    )
    drawn = weights.ravel() > 0
    from_leaves = sparse.csr_matrix(
        (weights.ravel()[drawn], (train.ravel()[drawn], np.repeat(np.arange(len(X_train)), n_trees)[drawn])),
        shape=(n_ids, len(X_train)),
    )
    return (to_leaves @ from_leaves).tocsr()


def predict(regressor, X) -> np.ndarray:
    """``regressor.predict(X)`` as a float array; for a fitted single-output scikit-learn forest with
    ``n_jobs=1``, the same numbers bit for bit, computed without the forest's machinery.

    scikit-learn's forest ``predict`` adds up its trees' predictions in order (with ``n_jobs=1``) and divides
    by their number; on one decision's inputs (500 roads x 5 actions, for FQI's greedy policy) its per-tree
    checks and dispatch cost about as much as the trees themselves. This sums ``tree_.predict`` of each
    tree in the same order on the same float32 inputs. Inputs the forest would reject (wrong width, not
    finite) go to its own ``predict``, which raises.
    """
    if (
        isinstance(regressor, (RandomForestRegressor, ExtraTreesRegressor))
        and regressor.n_jobs in (None, 1)
        and getattr(regressor, "n_outputs_", None) == 1
        and not sparse.issparse(X)
    ):
        X32 = np.ascontiguousarray(X, dtype=np.float32)
        if X32.ndim == 2 and X32.shape[1] == regressor.n_features_in_ and np.isfinite(X32).all():
            total = np.zeros(len(X32))
            for tree in regressor.estimators_:
                total += tree.tree_.predict(X32)[:, 0]
            total /= len(regressor.estimators_)
            return total
    return np.asarray(regressor.predict(X), dtype=float)


def make_regressor(name: str, *, n_estimators: int, min_samples_split: int, random_state, n_jobs: int | None):
    """A fresh, unfitted regressor of one of the tree families of thesis 002, sec. 3.3.

    Parameters
    ----------
    name : {"cart", "bagging", "extra-trees", "totally-randomized", "kd-tree"}
        ``"cart"``: one CART tree (``DecisionTreeRegressor``); ``"bagging"``: tree bagging, ``M`` CART trees
        on bootstrap replicas (``RandomForestRegressor(max_features=1.0, bootstrap=True)``);
        ``"extra-trees"``:
        ``ExtraTreesRegressor(max_features=1.0, bootstrap=False, criterion="squared_error")``, i.e. ``K`` =
        all
        inputs (Ernst et al. 2005 defaults); ``"totally-randomized"``: :class:`FrozenTotallyRandomizedTrees`;
        ``"kd-tree"``: :class:`KDTreeRegressor`.
    n_estimators : int
        ``M``, the number of trees (unused by ``"cart"`` and ``"kd-tree"``).
    min_samples_split : int
        ``nmin``.
    random_state : None, int or numpy.random.RandomState
        Seed of the randomized families (unused by ``"kd-tree"``). In FQI, ``"totally-randomized"`` keeps a
        fixed kernel only if the same instance (or the same seed) serves every iteration: see
        :data:`CONVERGENT`.
    n_jobs : int or None
        Parallel jobs of the ensembles (unused by ``"cart"`` and ``"kd-tree"``). With more than one,
        scikit-learn's forests add up their trees' predictions in whatever order the threads finish, so
        predictions can differ in the last bits from run to run; use 1 where runs must repeat exactly.

    Returns
    -------
    estimator
        A scikit-learn-compatible regressor.
    """
    match name:
        case "cart":
            return DecisionTreeRegressor(min_samples_split=min_samples_split, random_state=random_state)
        case "bagging":
            return RandomForestRegressor(
                n_estimators=n_estimators,
                max_features=1.0,
                bootstrap=True,
                min_samples_split=min_samples_split,
                random_state=random_state,
                n_jobs=n_jobs,
            )
        case "extra-trees":
            return ExtraTreesRegressor(
                n_estimators=n_estimators,
                max_features=1.0,
                bootstrap=False,
                criterion="squared_error",
                min_samples_split=min_samples_split,
                random_state=random_state,
                n_jobs=n_jobs,
            )
        case "totally-randomized":
            return FrozenTotallyRandomizedTrees(
                n_estimators=n_estimators,
                min_samples_split=min_samples_split,
                random_state=random_state,
                n_jobs=n_jobs,
            )
        case "kd-tree":
            return KDTreeRegressor(min_samples_split=min_samples_split)
    raise ValueError(f"name must be one of {', '.join(map(repr, CONVERGENT))}; got {name!r}")


def fqi_regressors(
    name: str, *, n_estimators: int, min_samples_split: int, random_state: int, n_jobs: int = 1
):
    """The ``regressor_factory`` of :func:`thesis_lib.highway.fqi.fitted_q_iteration` for one family.

    A family with a fixed kernel (:data:`CONVERGENT`) gets one instance for every iteration, so that its
    structure stays frozen (thesis 002 sec. 3.3); the others get a new regressor at iteration ``n``,
    seeded ``random_state + n``.
    """
    shared = make_regressor(
        name,
        n_estimators=n_estimators,
        min_samples_split=min_samples_split,
        random_state=random_state,
        n_jobs=n_jobs,
    )
    if CONVERGENT[name]:
        return lambda n: shared
    return lambda n: make_regressor(
        name,
        n_estimators=n_estimators,
        min_samples_split=min_samples_split,
        random_state=random_state + n,
        n_jobs=n_jobs,
    )
