"""Baselines: they learn label sets of unseen objects, answer constant labels, and are
scikit-learn estimators with the JointSVM's face."""

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.model_selection import GridSearchCV, GroupKFold
from sklearn.utils import estimator_checks

from affordpcl.evaluate.roc import roc_curve
from affordpcl.learn import JointSVM
from affordpcl.learn.baselines import KNeighborsBaseline, PolySVCBaseline, RandomForestBaseline

T = 11
BASELINES = [PolySVCBaseline, KNeighborsBaseline, lambda: RandomForestBaseline(n_estimators=30)]
IDS = ["svc", "knn", "forest"]


def _views(n_objects=24, views_per_object=8, seed=0, dims=48):
    """Objects of 4 families; a family shares a shape prototype and its label vector."""
    rng = np.random.default_rng(seed)
    labels = np.array(
        [
            [1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0],
            [0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0],
            [0, 0, 0, 1, 1, 1, 1, 1, 1, 0, 0],
            [0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1],
        ]
    )
    prototypes = rng.dirichlet(np.full(dims, 0.3), size=len(labels))
    family = np.arange(n_objects) % len(labels)
    objects = np.repeat(np.arange(n_objects), views_per_object)
    X = rng.gamma(prototypes[family[objects]] * dims * 2 + 0.05)
    return X * rng.uniform(1, 100, size=(len(X), 1)), labels[family[objects]], objects


@pytest.mark.parametrize("make", BASELINES, ids=IDS)
def test_learns_the_labels_of_unseen_objects(make):
    X, Y, objects = _views()
    test = objects % 4 == objects // 4 % 4  # whole objects held out, every family
    model = make().fit(X[~test], Y[~test])
    scores = model.predict_confidence(X[test])
    assert scores.shape == (test.sum(), T)
    assert np.all((scores >= 0) & (scores <= 1))
    assert roc_curve(Y[test], scores).auc > 0.95
    assert model.score(X[test], Y[test]) > 0.6
    np.testing.assert_array_equal(
        model.predict(X[test], threshold=0.5), (scores >= 0.5) & (scores > 0)
    )


@pytest.mark.parametrize("make", BASELINES, ids=IDS)
def test_constant_and_single_varying_labels(make):
    X, Y, _ = _views()
    Y = Y.copy()
    Y[:, 0], Y[:, 1] = 0, 1
    scores = make().fit(X, Y).predict_confidence(X)
    assert np.all(scores[:, 0] == 0) and np.all(scores[:, 1] == 1)
    single = Y[:, :3].copy()  # one varying label among constant ones
    scores = make().fit(X, single).predict_confidence(X)
    assert scores.shape == (len(X), 3)
    assert roc_curve(single[:, 2], scores[:, 2]).auc > 0.95


@pytest.mark.parametrize("make", BASELINES, ids=IDS)
def test_estimator_contract_and_grouped_search(make):
    X, Y, objects = _views()
    model = make()
    twin = clone(model)
    assert twin.get_params() == model.get_params() and twin is not model
    first = model.set_params(n_jobs=1).fit(X, Y).predict_confidence(X)
    np.testing.assert_array_equal(first, clone(model).fit(X, Y).predict_confidence(X))  # seeded
    grid = {"n_jobs": [1]} if not isinstance(model, KNeighborsBaseline) else {"n_neighbors": [3, 5]}
    search = GridSearchCV(model, grid, cv=GroupKFold(n_splits=3)).fit(X, Y, groups=objects)
    # Mean S on held-out objects, measured: SVC 0.966, k-NN 1.000, forest 0.918.
    floor = {"PolySVCBaseline": 0.94, "KNeighborsBaseline": 0.98, "RandomForestBaseline": 0.89}
    assert search.best_score_ > floor[type(model).__name__]


@pytest.mark.parametrize("make", BASELINES, ids=IDS)
def test_bad_inputs(make):
    X, Y, _ = _views(n_objects=8, views_per_object=4)
    bad_x = X.copy()
    bad_x[0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        make().fit(bad_x, Y)
    with pytest.raises(ValueError, match="0 and 1"):
        make().fit(X, Y * 2)
    with pytest.raises(ValueError, match="non-negative"):
        make().fit(-X, Y)
    with pytest.raises(ValueError, match="2-D"):
        make().fit(X, Y[:, 0])
    with pytest.raises(ValueError):
        make().fit(X, Y[:-1])
    model = make().fit(X, Y)
    with pytest.raises(ValueError, match="features"):
        model.predict_confidence(X[:, :10])


def test_neighbours_need_enough_samples():
    X, Y, _ = _views(n_objects=2, views_per_object=2)
    with pytest.raises(ValueError, match="at least 10 training samples"):
        KNeighborsBaseline(n_neighbors=10).fit(X, Y)


# scikit-learn's own checks that apply to a multi-label estimator with 0/1 targets (the
# others fit on regression or multi-class targets, which these learners reject by design).
SKLEARN_CHECKS = [
    "check_estimator_cloneable",
    "check_estimator_repr",
    "check_no_attributes_set_in_init",
    "check_estimators_unfitted",
    "check_do_not_raise_errors_in_init_or_set_params",
    "check_mixin_order",
    "check_complex_data",
    "check_estimators_empty_data_messages",
    "check_estimators_nan_inf",
    "check_estimator_sparse_matrix",
    "check_parameters_default_constructible",
    "check_get_params_invariance",
    "check_set_params",
    "check_fit1d",
    "check_requires_y_none",
    "check_fit_non_negative",
]
ESTIMATORS = [JointSVM, PolySVCBaseline, KNeighborsBaseline, RandomForestBaseline]


@pytest.mark.filterwarnings("ignore")
@pytest.mark.parametrize("estimator", ESTIMATORS, ids=lambda e: e.__name__)
@pytest.mark.parametrize("check", SKLEARN_CHECKS)
def test_sklearn_checks(estimator, check):
    getattr(estimator_checks, check)(estimator.__name__, estimator())


@pytest.mark.parametrize("estimator", ESTIMATORS, ids=lambda e: e.__name__)
def test_multilabel_versions_of_sklearn_checks(estimator):
    """Fit returns self, leaves its parameters alone, is idempotent, and its predictions do
    not depend on memory layout, sample order or batching."""
    X, Y, _ = _views(n_objects=12, views_per_object=6)
    model = estimator()
    if isinstance(model, RandomForestBaseline):
        model.set_params(n_estimators=20)
    params = model.get_params()
    assert model.fit(X, Y) is model
    assert model.get_params() == params and model.n_features_in_ == X.shape[1]
    scores = model.predict_confidence(X)
    np.testing.assert_allclose(
        model.fit(np.asfortranarray(X), Y).predict_confidence(X), scores, atol=1e-12
    )
    order = np.random.default_rng(0).permutation(len(X))
    np.testing.assert_allclose(model.predict_confidence(X[order]), scores[order], atol=1e-12)
    batched = np.vstack([model.predict_confidence(X[k : k + 7]) for k in range(0, len(X), 7)])
    np.testing.assert_allclose(batched, scores, atol=1e-12)
    readonly = X.copy()
    readonly.flags.writeable = False
    np.testing.assert_allclose(
        model.fit(readonly, Y).predict_confidence(readonly), scores, atol=1e-12
    )


def test_presence_scores_are_the_probabilities():
    rng = np.random.default_rng(0)
    X = rng.dirichlet(np.ones(20), size=40)
    Y = (X[:, :3] > 0.05).astype(np.uint8)
    for baseline in (KNeighborsBaseline(), RandomForestBaseline(n_estimators=20)):
        model = baseline.fit(X, Y)
        np.testing.assert_array_equal(model.predict_scores(X), model.predict_confidence(X))
