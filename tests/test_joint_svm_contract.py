"""The JointSVM as a scikit-learn estimator: the library's own estimator checks, clone,
grouped GridSearchCV, Pipeline, and parameter validation the way scikit-learn does it."""

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.datasets import make_multilabel_classification
from sklearn.model_selection import GridSearchCV, GroupKFold
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer
from sklearn.utils._param_validation import InvalidParameterError
from sklearn.utils.estimator_checks import parametrize_with_checks

from affordpcl.learn import JointSVM

_ONE_D = (
    "a 1-D target: the JointSVM learns 0/1 label matrices (scikit-learn's multilabel-indicator "
    "type); 1-D class labels are refused with a message saying so"
)
_NOT_ZERO_ONE = (
    "the check's target columns hold {1, 2}, not {0, 1}: a label indicator matrix is 0/1, "
    "and any other values are refused ('Only binary classification is supported')"
)
#: Each estimator check that does not apply, and why.
NOT_APPLICABLE = {
    "check_classifiers_one_label": _ONE_D,
    "check_classifiers_classes": _ONE_D + " (here strings)",
    "check_classifiers_train": _ONE_D,
    "check_estimators_dtypes": _NOT_ZERO_ONE,
    "check_classifier_data_not_an_array": _NOT_ZERO_ONE,
    "check_classifier_multioutput": (
        "it reads (decision_function > 0) as the prediction; decision_function is P1 eq. 1's "
        "raw score, and the label vector is decoded jointly from all of it (eq. 2)"
    ),
}


@parametrize_with_checks(
    [JointSVM(degree=3, n_calibration_folds=2)],
    expected_failed_checks=lambda estimator: NOT_APPLICABLE,
)
def test_scikit_learn_estimator_checks(estimator, check):
    check(estimator)


def _data(n=240, seed=0):
    X, Y = make_multilabel_classification(
        n_samples=n, n_features=30, n_classes=4, n_labels=2, random_state=seed
    )
    return X, Y, np.arange(n) % 12  # 12 "objects"


def test_clone_gives_an_unfitted_copy_with_the_same_parameters():
    model = JointSVM(degree=4, nu=0.3, threshold=0.1).fit(*_data()[:2])
    copy = clone(model)
    assert copy.get_params() == model.get_params()
    assert not hasattr(copy, "dual_coef_")


def test_grid_search_with_grouped_folds_refits_the_best():
    X, Y, groups = _data()
    search = GridSearchCV(
        JointSVM(n_calibration_folds=2), {"degree": [1, 3], "nu": [0.2, 0.5]}, cv=GroupKFold(3)
    )
    search.fit(X, Y, groups=groups)
    assert set(search.best_params_) == {"degree", "nu"}
    assert np.isfinite(search.cv_results_["mean_test_score"]).all()
    assert search.best_estimator_.predict(X).shape == Y.shape


def test_pipeline_passes_through():
    X, Y, _ = _data()
    pipeline = make_pipeline(FunctionTransformer(np.sqrt), JointSVM(degree=3)).fit(X, Y)
    direct = JointSVM(degree=3).fit(np.sqrt(X), Y)
    np.testing.assert_array_equal(pipeline.predict(X), direct.predict(np.sqrt(X)))


def test_hyper_parameters_are_keyword_only():
    with pytest.raises(TypeError):
        JointSVM(3)


@pytest.mark.parametrize(
    "params",
    [
        {"degree": 0},
        {"degree": -2},
        {"degree": "high"},
        {"nu": 1.0},
        {"nu": 0},
        {"sigma": 0},
        {"threshold": 1.5},
        {"threshold": "youden"},
        {"embedding": "uncentred"},
        {"n_calibration_folds": 1},
        {"coef0": -1},
        {"confidence_mode": "other"},
    ],
)
def test_bad_hyper_parameters_are_refused_at_fit(params):
    X, Y, _ = _data(60)
    with pytest.raises(InvalidParameterError, match=next(iter(params))):
        JointSVM(**params).fit(X, Y)
