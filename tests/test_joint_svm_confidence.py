"""The JointSVM's numbers, recomputed by hand: the calibration of P1 eq. 3 by an independent
least-squares solve, the residual and logistic of eqs. 4-5 in every confidence mode, eq. 6's
zeros, the median bias and the presence scores, and the normalised polynomial kernel against
its closed form (docs/algorithms.md sections 8.4, 8.9 and 9).

The data are chosen so that confidences are not saturated (overlapping classes, a low kernel
degree): where every confidence is 0.99, as on well-separated data, a swapped mode, a wrong
fit or another logistic location gives the same numbers and no test can tell them apart.
"""

import itertools

import numpy as np
import pytest
from sklearn.datasets import make_multilabel_classification

from affordpcl.learn import JointSVM, normalized_polynomial_kernel

MODES = ("closeness", "one_sided", "literal")
CALIBRATIONS = ("scalar", "per_affordance")
#: P1's logistic, written here rather than read from the model: a changed default must fail.
MU_LOGISTIC, SIGMA = 0.5, 0.1


@pytest.fixture(scope="module")
def data():
    """Overlapping classes: 4 labels, 300 samples of 20 count features."""
    X, Y = make_multilabel_classification(
        n_samples=300, n_features=20, n_classes=4, n_labels=2, random_state=3
    )
    return X.astype(float), Y


def _fit(data, **params):
    X, Y = data
    return JointSVM(degree=2, threshold=0.5, **params).fit(X, Y)


def _lstsq(raw, inferred):
    """(gamma, mu) minimising ||v - gamma r - mu||^2, by numpy's least-squares solver."""
    design = np.column_stack([raw, np.ones_like(raw)])
    (gamma, mu), *_ = np.linalg.lstsq(design, inferred.astype(float), rcond=None)
    return gamma, mu


def _calibration(raw, inferred, calibration):
    """gamma, mu as (T,) arrays: one fit on the stacked pairs, or one per column."""
    T = raw.shape[1]
    if calibration == "scalar":
        gamma, mu = _lstsq(raw.ravel(), inferred.ravel())
        return np.full(T, gamma), np.full(T, mu)
    fits = np.array([_lstsq(raw[:, t], inferred[:, t]) for t in range(T)])
    return fits[:, 0], fits[:, 1]


def _confidence(raw, inferred, gamma, mu, mode, mu_logistic=MU_LOGISTIC):
    """Eqs. 4-6 with the z of each mode (docs/algorithms.md section 9.3), element by element."""
    eta = inferred - gamma * raw - mu
    z = {"closeness": np.abs(eta), "one_sided": eta, "literal": -eta}[mode]
    return inferred / (1.0 + np.exp((z - mu_logistic) / SIGMA))


def _by_hand(model, X, mode, calibration, mu_logistic=MU_LOGISTIC):
    """The confidences a model of this variant should give on its own training set X (the
    in-sample calibration is fitted on exactly these raw and inferred values)."""
    raw, inferred = model.decision_function(X), model.predict_inferred(X)
    gamma, mu = _calibration(raw, inferred, calibration)
    return _confidence(raw, inferred, gamma, mu, mode, mu_logistic)


@pytest.fixture(scope="module")
def variants(data):
    return {
        (mode, calibration): _fit(data, confidence_mode=mode, calibration=calibration)
        for mode, calibration in itertools.product(MODES, CALIBRATIONS)
    }


def test_the_data_do_not_saturate_the_confidences(data, variants):
    """Most inferred labels' confidences lie well inside (0, 1) (measured: 61 % in (0.05, 0.95),
    median 0.92, against 0.99 on the well-separated data of test_joint_svm.py), so the checks
    below see the calibration and the logistic."""
    X, _ = data
    model = variants[("closeness", "per_affordance")]
    scores = model.predict_confidence(X)[model.predict_inferred(X) == 1]
    assert np.mean((scores > 0.05) & (scores < 0.95)) > 0.5
    assert np.median(scores) < 0.95


@pytest.mark.parametrize("calibration", CALIBRATIONS)
def test_gamma_and_mu_are_the_least_squares_fit(data, variants, calibration):
    X, _ = data
    model = variants[("closeness", calibration)]
    raw, inferred = model.decision_function(X), model.predict_inferred(X)
    gamma, mu = _calibration(raw, inferred, calibration)
    np.testing.assert_allclose(model.gamma_, gamma, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(model.mu_, mu, rtol=1e-9, atol=1e-12)
    # The two calibrations differ on these data (a swap of them would show).
    other = _calibration(raw, inferred, "scalar" if calibration != "scalar" else "per_affordance")
    assert np.abs(other[0] - gamma).max() > 0.1 * np.abs(gamma).max()


@pytest.mark.parametrize("mode, calibration", list(itertools.product(MODES, CALIBRATIONS)))
def test_each_variant_gives_its_own_confidences_and_no_other(data, variants, mode, calibration):
    """The model's confidences equal eqs. 4-6 of its own variant, and differ by at least 0.1
    somewhere from those of each of the five others: a swap of modes or calibrations fails."""
    X, _ = data
    model = variants[(mode, calibration)]
    scores = model.predict_confidence(X)
    np.testing.assert_allclose(scores, _by_hand(model, X, mode, calibration), atol=1e-9)
    for other_mode, other_calibration in itertools.product(MODES, CALIBRATIONS):
        if (other_mode, other_calibration) != (mode, calibration):
            other = _by_hand(model, X, other_mode, other_calibration)
            assert np.abs(scores - other).max() > 0.1, (other_mode, other_calibration)


def test_default_is_closeness_per_affordance_with_p1s_logistic(data, variants):
    X, _ = data
    default = JointSVM(degree=2, threshold=0.5).fit(*data)
    np.testing.assert_allclose(
        default.predict_confidence(X),
        _by_hand(default, X, "closeness", "per_affordance"),
        atol=1e-9,
    )


def test_logistic_location_is_used(data):
    """mu_logistic = 0.2 against 0.5: the hand formula with each location matches its own
    model only (a model that ignored the parameter, or used 0.5 for both, fails)."""
    X, _ = data
    moved = _fit(data, mu_logistic=0.2)
    scores = moved.predict_confidence(X)
    np.testing.assert_allclose(
        scores, _by_hand(moved, X, "closeness", "per_affordance", mu_logistic=0.2), atol=1e-9
    )
    assert np.abs(scores - _by_hand(moved, X, "closeness", "per_affordance")).max() > 0.1


def test_confidence_at_known_residuals():
    """Eq. 5 at fixed points: closeness gives 1/(1 + e^-5) at eta = 0, 1/2 at |eta| = 0.5;
    one_sided 1/(1 + e^-10) at eta = -0.5; literal 1/(1 + e^-10) at eta = +0.5."""
    raw = np.array([[0.0, 0.5, -0.5, 0.5]])
    inferred = np.array([[1, 1, 1, 0]])
    gamma, mu = np.ones(4), np.ones(4)  # eta = v - raw - 1 = [0, -0.5, 0.5, -1.5]
    expected = {
        "closeness": [1 / (1 + np.exp(-5)), 0.5, 0.5, 0.0],
        "one_sided": [1 / (1 + np.exp(-5)), 1 / (1 + np.exp(-10)), 0.5, 0.0],
        "literal": [1 / (1 + np.exp(-5)), 0.5, 1 / (1 + np.exp(-10)), 0.0],
    }
    for mode, values in expected.items():
        model = JointSVM(confidence_mode=mode)
        model.gamma_, model.mu_ = gamma, mu
        np.testing.assert_allclose(model._confidence(raw, inferred), [values], atol=1e-15)


def test_median_bias_is_the_median_residual_of_the_embedding(data):
    """bias="median" adds b = median_i (psi(y_i) - raw(x_i)) (section 8.9) to raw, with psi the
    centred embedding written out here; the dual is the same, so raw moves by b exactly; the
    calibration is then fitted to the shifted raw values."""
    X, Y = data
    plain = _fit(data)
    biased = _fit(data, bias="median")
    signs = 2.0 * Y - 1.0
    psi = (signs - signs.mean(axis=0)) / np.sqrt(Y.shape[1])
    expected = np.median(psi - plain.decision_function(X), axis=0)
    np.testing.assert_allclose(biased.bias_, expected, atol=1e-12)
    assert np.abs(expected).max() > 0.01  # not a zero that any offset would match
    np.testing.assert_allclose(
        biased.decision_function(X), plain.decision_function(X) + expected, atol=1e-12
    )
    np.testing.assert_allclose(
        biased.predict_confidence(X), _by_hand(biased, X, "closeness", "per_affordance"), atol=1e-9
    )
    assert np.abs(biased.predict_confidence(X) - plain.predict_confidence(X)).max() > 0.05


def test_presence_scores_are_the_logistic_of_the_calibrated_raw_value(data, variants):
    X, _ = data
    model = variants[("closeness", "per_affordance")]
    raw, inferred = model.decision_function(X), model.predict_inferred(X)
    gamma, mu = _calibration(raw, inferred, "per_affordance")
    expected = 1.0 / (1.0 + np.exp(-(gamma * raw + mu - MU_LOGISTIC) / SIGMA))
    np.testing.assert_allclose(model.predict_scores(X), expected, atol=1e-9)


def _closed_form(a, b, degree, coef0):
    """k(a, b) / sqrt(k(a, a) k(b, b)), k(u, v) = sign(<u, v> + c) |<u, v> + c|^d, one pair."""

    def k(u, v):
        s = sum(x * y for x, y in zip(u, v)) + coef0
        return np.sign(s) * abs(s) ** degree

    return k(a, b) / np.sqrt(k(a, a) * k(b, b))


@pytest.mark.parametrize("degree, coef0", [(1, 0.0), (2, 0.0), (3, 1.0), (2.5, 0.3), (20, 0.0)])
def test_normalised_polynomial_kernel_is_its_closed_form(degree, coef0):
    rng = np.random.default_rng(7)
    A, B = rng.random((5, 6)), rng.random((4, 6))
    expected = [[_closed_form(a, b, degree, coef0) for b in B] for a in A]
    np.testing.assert_allclose(
        normalized_polynomial_kernel(A, B, degree=degree, coef0=coef0), expected, rtol=1e-12
    )


def test_normalised_polynomial_kernel_known_values():
    """Orthogonal inputs give 0, parallel ones 1; a = (1, 1), b = (1, 0): <a, b> = 1, |a|^2 = 2,
    |b|^2 = 1, so (1/sqrt 2)^2 = 1/2 at d = 2, c = 0, and (1 + 1)^3 / sqrt((2 + 1)^3 (1 + 1)^3)
    at d = 3, c = 1."""
    a, b, c = np.array([[1.0, 1.0]]), np.array([[1.0, 0.0]]), np.array([[0.0, 1.0]])
    assert normalized_polynomial_kernel(b, c, degree=3, coef0=0)[0, 0] == 0.0
    assert normalized_polynomial_kernel(a, 2 * a, degree=3, coef0=0)[0, 0] == pytest.approx(1.0)
    assert normalized_polynomial_kernel(a, b, degree=2, coef0=0)[0, 0] == pytest.approx(0.5)
    assert normalized_polynomial_kernel(a, b, degree=3, coef0=1)[0, 0] == pytest.approx(
        8 / np.sqrt(27 * 8)
    )
    # A negative inner product keeps its sign under a fractional degree.
    negative = normalized_polynomial_kernel(np.array([[-1.0, 2.0]]), b, degree=1.5, coef0=0)
    assert negative[0, 0] == pytest.approx(-1 / 5**0.75)


def test_out_of_fold_calibration_is_the_fit_to_held_out_predictions(data):
    """calibration_source="out_of_fold" without groups: gamma, mu are the least-squares fit to
    the predictions of 5 models, each fitted without one unshuffled fifth of the rows
    (docs/algorithms.md section 9.2), refitted here fold by fold."""
    X, Y = data
    model = _fit(data, calibration_source="out_of_fold")
    raw, inferred = np.zeros(Y.shape), np.zeros(Y.shape, dtype=int)
    for held_out in np.array_split(np.arange(len(X)), 5):
        train = np.setdiff1d(np.arange(len(X)), held_out)
        fold = JointSVM(degree=2, threshold=0.5).fit(X[train], Y[train])
        raw[held_out] = fold.decision_function(X[held_out])
        inferred[held_out] = fold.predict_inferred(X[held_out])
    gamma, mu = _calibration(raw, inferred, "per_affordance")
    np.testing.assert_allclose(model.gamma_, gamma, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(model.mu_, mu, rtol=1e-9, atol=1e-12)
    in_sample = _fit(data)
    # In-sample raw values give another fit (measured: gamma differs by up to 0.014).
    assert np.abs(in_sample.gamma_ - gamma).max() > 0.005


def test_an_affordance_constant_in_training_gets_gamma_zero_and_its_rate(data):
    """A label every training sample has (or none has) centres to a zero embedding, so its
    raw value is 0 everywhere: no variance to fit, and section 9.1 says gamma = 0, mu = the
    mean inferred value (not 0/0)."""
    X, Y = data
    Y = Y.copy()
    Y[:, 0], Y[:, 1] = 1, 0
    model = JointSVM(degree=2, threshold=0.5).fit(X, Y)
    raw = model.decision_function(X)
    assert np.abs(raw[:, :2]).max() < 1e-12
    np.testing.assert_array_equal(model.gamma_[:2], [0.0, 0.0])
    np.testing.assert_allclose(model.mu_[:2], [1.0, 0.0])
    scores = model.predict_confidence(X)
    assert np.isfinite(scores).all()
    # eta = 0 for the always-present label: closeness p = 1 / (1 + e^-5) on every sample.
    np.testing.assert_allclose(scores[:, 0], 1 / (1 + np.exp(-MU_LOGISTIC / SIGMA)))
    assert np.all(scores[:, 1] == 0)


def test_predict_thresholds_the_confidences_inclusively_and_never_a_zero(data, variants):
    """predict (learn/_confidence_api.py): s >= tau and s > 0; tau in [0, 1] both ends
    included; a baseline's default tau is 0.5; classes_ and the estimator tags say 0/1
    multi-label."""
    from affordpcl.learn import KNeighborsBaseline

    X, Y = data
    model = variants[("closeness", "per_affordance")]
    scores = model.predict_confidence(X)
    positive = np.sort(scores[scores > 0])
    tau = float(positive[len(positive) // 2])  # a threshold that one score equals exactly
    np.testing.assert_array_equal(model.predict(X, threshold=tau), (scores >= tau) & (scores > 0))
    assert (scores == tau).any() and model.predict(X, threshold=tau)[scores == tau].all()
    np.testing.assert_array_equal(model.predict(X, threshold=0.0), scores > 0)
    assert not model.predict(X, threshold=1.0).any()  # confidences stay below 1 here
    for bad in (-0.1, 1.1):
        with pytest.raises(ValueError, match="threshold"):
            model.predict(X, threshold=bad)
    knn = KNeighborsBaseline().fit(X, Y)
    np.testing.assert_array_equal(knn.predict(X), knn.predict(X, threshold=0.5))
    assert not np.array_equal(knn.predict(X), knn.predict(X, threshold=0.3))
    assert [c.tolist() for c in model.classes_] == [[0, 1]] * Y.shape[1]
    tags = model.__sklearn_tags__()
    assert tags.target_tags.multi_output and not tags.target_tags.single_output
    assert tags.target_tags.required and tags.input_tags.positive_only
    assert tags.classifier_tags.multi_label and not tags.classifier_tags.multi_class
