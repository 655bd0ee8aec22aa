"""JointSVM (MMR): the dual it solves, what it learns, its confidences and its estimator API."""

import numpy as np
import pytest
from scipy.optimize import minimize
from sklearn.base import clone
from sklearn.datasets import make_multilabel_classification
from sklearn.exceptions import FitFailedWarning, NotFittedError
from sklearn.metrics import f1_score
from sklearn.model_selection import GridSearchCV, GroupKFold

from affordpcl.learn import JointSVM, normalized_polynomial_kernel, select_model

LABELS = np.array([[1, 1, 0, 0, 0], [0, 0, 1, 1, 0], [0, 1, 0, 1, 1]])


def _data(n_per_class=30, seed=0, dims=144, spread=30.0):
    """Histograms drawn around three prototypes, one label vector per prototype."""
    rng = np.random.default_rng(seed)
    prototypes = rng.dirichlet(np.full(dims, 0.3), size=len(LABELS))
    X, Y, groups = [], [], []
    for k, prototype in enumerate(prototypes):
        X.append(rng.dirichlet(prototype * dims * spread + 0.05, size=n_per_class))
        Y.append(np.repeat(LABELS[k][None], n_per_class, axis=0))
        groups += [f"object{k}_{j % 5}" for j in range(n_per_class)]
    return np.vstack(X), np.vstack(Y), np.array(groups)


def _dual_objective(beta, Q):
    return beta.sum() - 0.5 * beta @ Q @ beta


def _box_qp(Q, C):
    """Reference solution of the MMR dual by a general bound-constrained optimiser."""
    result = minimize(
        lambda b: 0.5 * b @ Q @ b - b.sum(),
        np.zeros(len(Q)),
        jac=lambda b: Q @ b - 1,
        bounds=[(0, C)] * len(Q),
        method="L-BFGS-B",
        options={"ftol": 1e-15, "gtol": 1e-12, "maxiter": 10000},
    )
    return result.x


#: lambda^2 of docs/algorithms.md section 8.6: the constant coordinate of centred embeddings.
CONSTANT = 1e-3


def _embedding(Y, centred: bool):
    """psi(y) of docs/algorithms.md section 8.6 with its constant coordinate (centred only),
    written out independently of the model."""
    signs = 2.0 * Y - 1
    offset = signs.mean(axis=0) if centred else 0.0
    psi = (signs - offset) / np.sqrt(Y.shape[1])
    return np.hstack([psi, np.full((len(Y), 1), np.sqrt(CONSTANT))]) if centred else psi


@pytest.mark.parametrize("embedding", ["centred", "paper"])
def test_one_class_solution_solves_the_mmr_dual(embedding):
    X, Y, _ = _data(n_per_class=20)
    model = JointSVM(nu=0.3, tol=1e-6, embedding=embedding).fit(X, Y)
    Xn = X / X.sum(axis=1, keepdims=True)
    psi = _embedding(Y, embedding == "centred")
    Kx = normalized_polynomial_kernel(Xn, Xn, degree=model.degree_, coef0=model.coef0)
    Q = Kx * (psi @ psi.T)
    beta = np.zeros(len(X))
    beta[model.support_] = model.dual_coef_
    assert np.all(beta >= -1e-9) and np.all(beta <= model.C_ + 1e-9)
    gradient = Q @ beta - 1
    free = (beta > 1e-6) & (beta < model.C_ - 1e-6)
    assert free.any()
    assert np.abs(gradient[free]).max() < 1e-3  # KKT on free variables
    assert gradient[beta <= 1e-6].min() > -1e-3  # at the lower bound
    reference = _box_qp(Q, model.C_)
    assert _dual_objective(beta, Q) == pytest.approx(_dual_objective(reference, Q), rel=1e-4)


def test_centred_mmr_matches_its_primal_with_explicit_features():
    """With the cosine kernel (degree 1) the feature map is explicit, phi(x) = x / |x|, so
    the primal min 1/2 |W|^2 + C sum max(0, 1 - <psi(y_i), W phi(x_i)>) can be evaluated at
    the model's W = sum_i b_i psi(y_i) phi(x_i)': strong duality makes it equal the dual's
    optimum, and raw(x) must be W phi(x)."""
    X, Y, _ = _data(n_per_class=15)
    model = JointSVM(degree=1, nu=0.3, tol=1e-8).fit(X, Y)
    phi = X / np.linalg.norm(X, axis=1, keepdims=True)
    psi = _embedding(Y, centred=True)
    beta = np.zeros(len(X))
    beta[model.support_] = model.dual_coef_
    W = (beta[:, None] * psi).T @ phi  # (T + 1, d): the last row is the constant coordinate's
    margins = np.einsum("it,it->i", psi, phi @ W.T)
    primal = 0.5 * np.sum(W**2) + model.C_ * np.maximum(0, 1 - margins).sum()
    dual = _dual_objective(beta, (phi @ phi.T) * (psi @ psi.T))
    assert primal == pytest.approx(dual, rel=1e-3)
    np.testing.assert_allclose(model.decision_function(X), phi @ W[:-1].T, atol=1e-10)


def test_centring_lets_rare_labels_be_inferred():
    """11 labels, each on 20-40 % of the samples, 3 per sample on average: with the paper's
    embedding (no offset) every prediction is pulled towards the absent side of every label,
    so few are inferred; the centred embedding predicts the deviation from the mean label
    vector. Measured at seed 0: micro-F1 0.40 against 0.15, recall 0.27 against 0.08."""
    X, Y = make_multilabel_classification(
        n_samples=1500, n_features=144, n_classes=11, n_labels=3, random_state=0
    )
    f1, recall = {}, {}
    for embedding in ("centred", "paper"):
        model = JointSVM(degree=3, embedding=embedding, threshold=0.5).fit(X[:1000], Y[:1000])
        inferred = model.predict_inferred(X[1000:])
        f1[embedding] = f1_score(Y[1000:], inferred, average="micro")
        recall[embedding] = inferred[Y[1000:] == 1].mean()
    assert f1["centred"] > f1["paper"] + 0.15
    assert recall["centred"] > 2 * recall["paper"]


def test_learns_label_vectors_of_new_samples():
    X, Y, _ = _data(seed=0)
    train = np.arange(len(X)) % 3 != 0
    model = JointSVM().fit(X[train], Y[train])
    X_test, Y_test = X[~train], Y[~train]
    inferred = model.predict_inferred(X_test)
    assert (inferred == Y_test).all(axis=1).mean() >= 0.95
    scores = model.predict_confidence(X_test)
    assert np.all((scores >= 0) & (scores <= 1))
    assert np.all(scores[inferred == 0] == 0)  # '-' in paper 1's Table 2
    assert np.median(scores[inferred == 1]) > 0.8
    np.testing.assert_array_equal(model.predict(X_test, threshold=0.5), scores >= 0.5)


def test_candidates_are_training_label_vectors():
    X, Y, _ = _data()
    model = JointSVM().fit(X, Y)
    rows = {tuple(r) for r in model.predict_inferred(X)}
    assert rows <= {tuple(r) for r in LABELS}
    hypercube = JointSVM(decoding="hypercube").fit(X, Y)
    assert hypercube.predict_inferred(X).shape == Y.shape


def test_user_output_kernel_equal_to_the_linear_one_gives_the_same_model():
    X, Y, _ = _data(n_per_class=15)
    linear = JointSVM().fit(X, Y)
    custom = JointSVM(output_kernel=lambda A, B: A @ B.T / A.shape[1]).fit(X, Y)
    np.testing.assert_allclose(
        linear.predict_confidence(X), custom.predict_confidence(X), atol=1e-8
    )


@pytest.mark.parametrize("mode", ["closeness", "one_sided", "literal"])
@pytest.mark.parametrize("calibration", ["scalar", "per_affordance"])
def test_confidence_variants_stay_in_range(mode, calibration):
    X, Y, groups = _data(n_per_class=15)
    model = JointSVM(confidence_mode=mode, calibration=calibration).fit(X, Y, groups=groups)
    scores = model.predict_confidence(X)
    assert np.all((scores >= 0) & (scores <= 1))
    assert model.gamma_.shape == (Y.shape[1],)


@pytest.mark.parametrize("calibration", ["scalar", "per_affordance"])
def test_presence_scores_follow_the_raw_predictions_for_every_affordance(calibration):
    """predict_scores: defined where the confidences are 0, in (0, 1), ordered as each
    affordance's raw prediction, and high exactly where the affordance is learnt."""
    X, Y, _ = _data(seed=0)
    train = np.arange(len(X)) % 3 != 0
    test_X, test_Y = X[~train], Y[~train]
    model = JointSVM(calibration=calibration).fit(X[train], Y[train])
    scores, raw = model.predict_scores(test_X), model.decision_function(test_X)
    confidences = model.predict_confidence(test_X)
    assert scores.shape == test_Y.shape and np.all((scores > 0) & (scores < 1))
    assert np.all(scores[confidences == 0] > 0)  # not zeroed where not inferred
    for t in range(Y.shape[1]):
        assert model.gamma_[t] > 0
        assert np.array_equal(
            np.argsort(scores[:, t], kind="stable"), np.argsort(raw[:, t], kind="stable")
        )
        assert scores[test_Y[:, t] == 1, t].min() > scores[test_Y[:, t] == 0, t].max()
    with pytest.raises(NotFittedError):
        JointSVM().predict_scores(test_X)


def test_out_of_fold_calibration_by_group():
    X, Y, groups = _data(n_per_class=15)
    model = JointSVM(calibration_source="out_of_fold").fit(X, Y, groups=groups)
    assert np.isfinite(model.gamma_).all() and np.isfinite(model.mu_).all()
    with pytest.raises(ValueError, match="groups"):
        JointSVM(calibration_source="out_of_fold").fit(X, Y, groups=groups[:-1])


def test_deterministic():
    X, Y, _ = _data()
    a = JointSVM().fit(X, Y).predict_confidence(X)
    b = JointSVM().fit(X, Y).predict_confidence(X)
    np.testing.assert_array_equal(a, b)


def test_sklearn_estimator_contract_and_grouped_grid_search():
    X, Y, groups = _data()
    model = JointSVM(nu=0.4)
    assert clone(model).get_params() == model.get_params()
    assert model.set_params(degree=2).degree == 2
    search = GridSearchCV(
        JointSVM(), {"degree": [1, 3], "nu": [0.1, 0.5]}, cv=GroupKFold(n_splits=3)
    )
    search.fit(X, Y, groups=groups)
    assert set(search.best_params_) == {"degree", "nu"}
    assert search.best_score_ > 0.98  # measured 0.9896 (every point of this grid 0.989-0.990)


def test_grid_search_finds_the_known_best_embedding():
    """A grid with a known best: on 11 labels that each occur on 20-40 % of the samples the
    paper's uncentred embedding pulls every prediction towards "absent" (section 8.6), so the
    centred one wins at every nu. Measured (4 grouped folds): S 0.083 centred against 0.015-
    0.019 paper."""
    X, Y = make_multilabel_classification(
        n_samples=400, n_features=144, n_classes=11, n_labels=3, random_state=0
    )
    groups = np.arange(len(X)) % 8
    search = select_model(
        X,
        Y,
        groups,
        param_grid={"embedding": ["centred", "paper"], "nu": [0.2, 0.5]},
        n_splits=4,
        base=JointSVM(degree=3, threshold=0.5),
        progress=False,
    )
    assert search.best_params_["embedding"] == "centred"
    scores = dict(
        zip(
            [(p["embedding"], p["nu"]) for p in search.cv_results_["params"]],
            search.cv_results_["mean_test_score"],
        )
    )
    for nu in (0.2, 0.5):
        assert scores[("centred", nu)] > scores[("paper", nu)] + 0.04
    assert search.best_score_ == pytest.approx(0.083, abs=0.02)


@pytest.mark.parametrize(
    "params, message",
    [
        ({"nu": 0.0}, "nu"),
        ({"nu": 1.5}, "nu"),
        ({"degree": 0}, "degree"),
        ({"sigma": 0}, "sigma"),
        ({"confidence_mode": "sure"}, "confidence_mode"),
        ({"decoding": "x"}, "decoding"),
        ({"calibration": "x"}, "calibration"),
        ({"n_calibration_folds": 1}, "folds"),
    ],
)
def test_invalid_parameters(params, message):
    X, Y, _ = _data(n_per_class=5)
    with pytest.raises(ValueError, match=message):
        JointSVM(**params).fit(X, Y)


def test_invalid_inputs():
    X, Y, _ = _data(n_per_class=5)
    with pytest.raises(ValueError, match="0 and 1"):
        JointSVM().fit(X, Y * 2)
    with pytest.raises(ValueError, match="0 and 1"):
        JointSVM().fit(X, Y - 0.5)
    with pytest.raises(ValueError, match="2-D"):
        JointSVM().fit(X, Y[:, 0])
    for bad in (np.nan, np.inf):
        broken = X.copy()
        broken[3, 7] = bad
        with pytest.raises(ValueError, match="NaN|infinity"):
            JointSVM().fit(broken, Y)
    broken_y = Y.astype(float)
    broken_y[0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        JointSVM().fit(X, broken_y)
    with pytest.raises(ValueError, match="at least 2"):
        JointSVM().fit(X[:1], Y[:1])
    with pytest.raises(ValueError, match="non-negative"):
        JointSVM().fit(-X, Y)
    with pytest.raises(ValueError, match="positive sum"):
        JointSVM().fit(np.vstack([X[:-1], np.zeros((1, X.shape[1]))]), Y)
    with pytest.raises(ValueError):
        JointSVM().fit(X, Y[:-1])
    with pytest.raises(NotFittedError):
        JointSVM().predict_confidence(X)
    model = JointSVM().fit(X, Y)
    with pytest.raises(ValueError, match="features"):
        model.predict_confidence(X[:, :10])
    with pytest.raises(ValueError, match="threshold"):
        model.predict(X, threshold=2)


@pytest.mark.filterwarnings("ignore:One or more of the test scores are non-finite")
def test_select_model_in_parallel_with_progress_and_failing_points(capsys):
    X, Y, groups = _data(n_per_class=12)
    grid = {"degree": [1, 3], "nu": [0.2, 1.5]}  # nu = 1.5 is invalid: those fits fail
    with pytest.warns(FitFailedWarning):
        serial = select_model(X, Y, groups, param_grid=grid, n_splits=3, progress=True)
    assert "/12 " in capsys.readouterr().err  # a bar over 4 points x 3 folds
    scores = serial.cv_results_["mean_test_score"]
    assert np.isnan(scores[np.array(serial.cv_results_["param_nu"]) == 1.5]).all()
    assert serial.best_params_["nu"] == 0.2
    with pytest.warns(FitFailedWarning):
        parallel = select_model(X, Y, groups, param_grid=grid, n_splits=3, n_jobs=2, progress=False)
    np.testing.assert_array_equal(parallel.cv_results_["mean_test_score"], scores)
    with pytest.raises(ValueError, match="fits failed"):
        select_model(X, Y, groups, param_grid={"nu": [1.5]}, n_splits=3, progress=False)
    with pytest.raises(ValueError, match="one entry per sample"):
        select_model(X, Y, groups[:-1])
