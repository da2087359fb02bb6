"""Tree regressors and their kernels against exact answers (thesis 002, sec. 3.3, eqs. 3.3-3.4, claim C12)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import sparse
from sklearn.ensemble import BaggingRegressor, ExtraTreesRegressor
from sklearn.tree import DecisionTreeRegressor

from thesis_lib.highway.trees import (
    CONVERGENT,
    FrozenTotallyRandomizedTrees,
    KDTreeRegressor,
    ensemble_kernel,
    make_regressor,
    predict,
)


def inputs_with_an_action_column(n=80, seed=0):
    """Two continuous features and an integer 'action' feature in {0, 1, 2}, as FQI feeds the regressor."""
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-1, 1, (n, 2)), rng.integers(0, 3, n)])


@pytest.mark.parametrize("name", list(CONVERGENT))
def test_kernel_rows_sum_to_one_and_reproduce_the_prediction(name):
    X, Z = inputs_with_an_action_column(80, 0), inputs_with_an_action_column(30, 1)
    y = np.random.default_rng(2).standard_normal(80)
    model = make_regressor(name, n_estimators=5, min_samples_split=4, random_state=0, n_jobs=1).fit(X, y)
    K = ensemble_kernel(model, X, Z)
    assert sparse.isspmatrix_csr(K) and K.shape == (30, 80)
    assert K.min() >= 0
    np.testing.assert_allclose(np.asarray(K.sum(axis=1)).ravel(), 1.0, rtol=0, atol=1e-12)  # eq. 3.3, C12
    np.testing.assert_allclose(K @ y, model.predict(Z), rtol=0, atol=1e-10)  # eq. 3.2 with the kernel of 3.4


def test_kernel_of_a_single_tree_is_the_leaf_average():
    X = inputs_with_an_action_column(40)
    y = np.arange(40.0)
    tree = DecisionTreeRegressor(min_samples_split=10, random_state=0).fit(X, y)
    K = ensemble_kernel(tree, X, X).toarray()
    leaves = tree.apply(X)
    same_leaf = leaves[:, None] == leaves[None, :]
    np.testing.assert_allclose(K, same_leaf / same_leaf.sum(axis=1, keepdims=True), atol=1e-15)


def test_kernel_rejects_unsupported_models_and_foreign_training_inputs():
    X = inputs_with_an_action_column(40)
    y = np.random.default_rng(0).standard_normal(40)
    with pytest.raises(TypeError, match="ensemble_kernel supports"):
        ensemble_kernel(BaggingRegressor(n_estimators=2, random_state=0).fit(X, y), X, X)
    kd_tree = KDTreeRegressor(min_samples_split=2).fit(X, y)
    with pytest.raises(ValueError, match="X_train"):
        ensemble_kernel(kd_tree, X[:5], X)


def test_kd_tree_cuts_at_the_local_median_cycling_the_directions():
    rng = np.random.default_rng(3)
    X, y = rng.random((16, 2)), rng.random(16)
    tree = KDTreeRegressor(min_samples_split=2).fit(X, y)
    assert tree.feature_[0] == 0 and tree.threshold_[0] == np.median(X[:, 0])
    left_half = X[:, 0] <= np.median(X[:, 0])
    for child, members in ((tree.children_left_[0], left_half), (tree.children_right_[0], ~left_half)):
        assert tree.n_node_samples_[child] == 8
        assert tree.feature_[child] == 1 and tree.threshold_[child] == np.median(X[members, 1])
    # leaves of one sample each: the tree interpolates distinct training points
    np.testing.assert_array_equal(tree.predict(X), y)


def test_kd_tree_with_ties_skips_constant_directions_and_keeps_both_halves_non_empty():
    X = np.column_stack([np.full(4, 7.0), [0.0, 1.0, 1.0, 1.0]])
    tree = KDTreeRegressor(min_samples_split=2).fit(X, np.arange(4.0))
    assert tree.feature_[0] == 1  # input 0 is constant: the next direction is tried
    assert tree.threshold_[0] == 0.0  # the median 1 is the maximum: cut below it
    np.testing.assert_array_equal(
        tree.n_node_samples_[[tree.children_left_[0], tree.children_right_[0]]], [1, 3]
    )
    np.testing.assert_allclose(tree.predict([[7.0, 1.0]]), [2.0])  # the 3 tied samples form a leaf
    constant = KDTreeRegressor().fit(np.ones((5, 3)), np.arange(5.0))
    assert len(constant.feature_) == 1 and constant.predict([[0.0, 0.0, 0.0]])[0] == 2.0


def test_kd_tree_is_deterministic_output_independent_and_respects_nmin():
    X = inputs_with_an_action_column(200)
    rng = np.random.default_rng(4)
    a = KDTreeRegressor(min_samples_split=5).fit(X, rng.standard_normal(200))
    b = KDTreeRegressor(min_samples_split=5).fit(X, np.zeros(200))
    for attribute in ("feature_", "threshold_", "children_left_", "children_right_", "n_node_samples_"):
        np.testing.assert_array_equal(getattr(a, attribute), getattr(b, attribute))
    np.testing.assert_array_equal(a.apply(X), b.apply(X))
    assert np.all(a.n_node_samples_[a.feature_ >= 0] >= 5)
    leaf_of = a.apply(X)
    for leaf in np.unique(leaf_of):  # a leaf is small, or its inputs are all equal
        assert a.n_node_samples_[leaf] < 5 or np.ptp(X[leaf_of == leaf], axis=0).max() == 0


def test_frozen_trees_predict_leaf_means_and_keep_their_structure_across_fits():
    X = inputs_with_an_action_column(60)
    rng = np.random.default_rng(5)
    y1, y2 = rng.standard_normal(60), rng.standard_normal(60)
    model = FrozenTotallyRandomizedTrees(n_estimators=4, min_samples_split=6, random_state=7).fit(X, y1)
    forest, leaves = model.estimator_, model.apply(X)
    model.fit(X, y2)
    assert model.estimator_ is forest  # not regrown
    np.testing.assert_array_equal(model.apply(X), leaves)
    Z = inputs_with_an_action_column(10, seed=6)
    query = model.apply(Z)
    expected = np.mean(
        [[y2[leaves[:, m] == query[z, m]].mean() for m in range(4)] for z in range(10)], axis=1
    )
    np.testing.assert_allclose(model.predict(Z), expected, atol=1e-12)
    model.fit(X[:50], y2[:50])  # other inputs: a new structure, fitted to them
    assert model.estimator_ is not forest
    np.testing.assert_allclose(ensemble_kernel(model, X[:50], Z) @ y2[:50], model.predict(Z), atol=1e-12)


def test_frozen_trees_do_not_stop_on_constant_targets_unlike_sklearn_max_features_1():
    X = inputs_with_an_action_column(50)
    X[:, 2] += np.random.default_rng(8).uniform(0, 0.1, 50)  # distinct rows
    frozen = FrozenTotallyRandomizedTrees(n_estimators=3, min_samples_split=2, random_state=0).fit(
        X, np.zeros(50)
    )
    leaves = frozen.apply(X)
    assert all(len(np.unique(leaves[:, m])) == 50 for m in range(3))  # one sample per leaf
    sklearn_k1 = ExtraTreesRegressor(n_estimators=3, max_features=1, random_state=0).fit(X, np.zeros(50))
    assert all(tree.tree_.node_count == 1 for tree in sklearn_k1.estimators_)
    y = np.random.default_rng(9).standard_normal(50)
    np.testing.assert_allclose(frozen.fit(X, y).predict(X), y, atol=1e-12)


def test_frozen_trees_are_reproducible_from_their_seed():
    X = inputs_with_an_action_column(60)
    y = np.random.default_rng(10).standard_normal(60)
    a, b = (FrozenTotallyRandomizedTrees(n_estimators=3, random_state=11).fit(X, y) for _ in range(2))
    np.testing.assert_array_equal(a.apply(X), b.apply(X))
    np.testing.assert_array_equal(a.predict(X), b.predict(X))


@pytest.mark.parametrize(
    ("model", "field"),
    [
        (KDTreeRegressor(min_samples_split=1), "min_samples_split"),
        (KDTreeRegressor(min_samples_split=2.5), "min_samples_split"),
        (FrozenTotallyRandomizedTrees(n_estimators=0), "n_estimators"),
        (FrozenTotallyRandomizedTrees(min_samples_split=True), "min_samples_split"),
        (FrozenTotallyRandomizedTrees(n_jobs=0), "n_jobs"),
    ],
)
def test_bad_hyperparameters_are_rejected_at_fit(model, field):
    with pytest.raises(ValueError, match=field):
        model.fit(np.zeros((4, 2)), np.zeros(4))


def test_make_regressor_knows_the_five_families():
    assert set(CONVERGENT) == {"cart", "bagging", "extra-trees", "totally-randomized", "kd-tree"}
    assert {name for name, fixed in CONVERGENT.items() if fixed} == {"kd-tree", "totally-randomized"}
    with pytest.raises(ValueError, match="'cart', 'bagging', 'extra-trees', 'totally-randomized', 'kd-tree'"):
        make_regressor("svm", n_estimators=5, min_samples_split=2, random_state=0, n_jobs=1)
    extra = make_regressor("extra-trees", n_estimators=7, min_samples_split=3, random_state=0, n_jobs=1)
    assert (extra.max_features, extra.bootstrap, extra.n_estimators, extra.min_samples_split) == (
        1.0,
        False,
        7,
        3,
    )
    bagging = make_regressor("bagging", n_estimators=7, min_samples_split=3, random_state=0, n_jobs=1)
    assert (bagging.max_features, bagging.bootstrap) == (1.0, True)


def test_fqi_regressors_freeze_only_the_convergent_families():
    from thesis_lib.highway.trees import CONVERGENT, fqi_regressors

    for name, convergent in CONVERGENT.items():
        factory = fqi_regressors(name, n_estimators=3, min_samples_split=5, random_state=0)
        assert (factory(1) is factory(2)) == convergent, name


@pytest.mark.parametrize("name", ["bagging", "extra-trees"])
def test_predict_gives_the_forest_s_own_predictions_bit_for_bit(name):
    X = inputs_with_an_action_column(300, seed=1)
    y = np.sin(3 * X[:, 0]) + X[:, 2]
    forest = make_regressor(name, n_estimators=7, min_samples_split=2, random_state=0, n_jobs=1).fit(X, y)
    queries = inputs_with_an_action_column(500, seed=2)
    np.testing.assert_array_equal(predict(forest, queries), forest.predict(queries))
    with pytest.raises(ValueError, match="features"):
        predict(forest, queries[:, :2])


def test_predict_of_another_regressor_is_its_own():
    X = inputs_with_an_action_column(100)
    tree = DecisionTreeRegressor(random_state=0).fit(X, X[:, 0])
    np.testing.assert_array_equal(predict(tree, X[:10]), tree.predict(X[:10]))
