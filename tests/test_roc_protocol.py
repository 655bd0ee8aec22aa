"""ROC curves and AUC, threshold averaging, the balanced training draw, grouped model selection."""

import numpy as np
import pytest
from sklearn.metrics import roc_auc_score

from affordpcl.evaluate import average_roc, rank_auc, roc_curve
from affordpcl.learn import balanced_draw, select_model


def test_perfect_and_inverted_scores():
    truth = np.array([[1, 0], [0, 1], [1, 0]])
    assert roc_curve(truth, truth * 0.9).auc == pytest.approx(1.0)
    assert roc_curve(truth, (1 - truth) * 0.9).auc == pytest.approx(0.0)


def test_auc_matches_sklearn_on_distinct_scores():
    rng = np.random.default_rng(0)
    truth = rng.integers(0, 2, size=500)
    scores = np.clip(truth * 0.3 + rng.uniform(0, 0.7, size=500), 0, 1)
    # A fine threshold grid resolves every distinct score: the curve is the exact ROC.
    curve = roc_curve(truth, scores, thresholds=np.unique(np.r_[scores, 0, 1]))
    assert curve.auc == pytest.approx(roc_auc_score(truth, scores), abs=1e-9)


def test_uninferred_affordances_jump_to_the_corner():
    """Scores of 0 are 'no prediction': only tau = 0 predicts them, giving (1, 1)."""
    truth = np.array([1, 1, 0, 0])
    scores = np.array([0.8, 0.0, 0.0, 0.0])
    curve = roc_curve(truth, scores, thresholds=[0.0, 0.5, 1.0])
    np.testing.assert_allclose(curve.tpr, [1.0, 0.5, 0.0])
    np.testing.assert_allclose(curve.fpr, [1.0, 0.0, 0.0])
    assert curve.auc == pytest.approx(0.75)


def test_threshold_averaging():
    truth = np.array([1, 0, 1, 0])
    a = roc_curve(truth, [0.9, 0.1, 0.8, 0.2])
    b = roc_curve(truth, [0.2, 0.8, 0.9, 0.1])
    averaged = average_roc([a, b])
    np.testing.assert_allclose(averaged.mean.tpr, (a.tpr + b.tpr) / 2)
    assert averaged.auc_mean == pytest.approx((a.auc + b.auc) / 2)
    assert averaged.auc_sd == pytest.approx(abs(a.auc - b.auc) / 2)
    with pytest.raises(ValueError, match="share"):
        average_roc([a, roc_curve(truth, [0.9, 0.1, 0.8, 0.2], thresholds=[0.0, 1.0])])


def test_roc_input_errors():
    with pytest.raises(ValueError, match="positive and negative"):
        roc_curve([1, 1], [0.5, 0.5])
    with pytest.raises(ValueError, match="differ"):
        roc_curve([1, 0], [0.5])


def test_the_area_closes_the_curve_at_both_corners():
    """One threshold, one point (FPR 1/2, TPR 1): the area runs (0, 0) -> point -> (1, 1),
    1/4 + 1/2; the closing corners are added, not read from the curve."""
    curve = roc_curve([1, 0, 0, 1], [0.9, 0.6, 0.1, 0.7], thresholds=[0.5])
    np.testing.assert_array_equal(curve.fpr, [0.5])
    np.testing.assert_array_equal(curve.tpr, [1.0])
    assert curve.auc == pytest.approx(0.75, abs=1e-12)
    # Only (0.5, 0.5): the diagonal's area.
    half = roc_curve([1, 1, 0, 0], [0.7, 0.6, 0.7, 0.6], thresholds=[0.65])
    assert half.auc == pytest.approx(0.5, abs=1e-12)


def test_the_default_grid_is_paper_1s_hundredths():
    curve = roc_curve([1, 0], [0.6, 0.2])
    np.testing.assert_allclose(curve.thresholds, np.arange(101) / 100, atol=1e-15)
    with pytest.raises(AttributeError):  # curves are values: frozen
        curve.auc_grid = None  # type: ignore[misc]


def test_averaging_is_per_threshold_in_both_rates():
    truth = np.array([1, 0, 1, 0])
    curves = [roc_curve(truth, s) for s in ([0.9, 0.1, 0.8, 0.2], [0.2, 0.8, 0.9, 0.1])]
    curves.append(roc_curve(truth, [0.5, 0.5, 0.4, 0.3]))
    averaged = average_roc(curves, exact_aucs=[1.0, 0.5, 0.75])
    np.testing.assert_allclose(averaged.mean.fpr, np.mean([c.fpr for c in curves], axis=0))
    np.testing.assert_allclose(averaged.mean.tpr, np.mean([c.tpr for c in curves], axis=0))
    assert averaged.aucs == [1.0, 0.5, 0.75]
    for wrong in ([1.0, 0.5], [1.0, 0.5, 0.75, 0.2]):
        with pytest.raises(ValueError, match="exact AUCs"):
            average_roc(curves, exact_aucs=wrong)


def test_roc_needs_both_classes_and_one_size():
    for truth in ([1, 1], [0, 0]):
        with pytest.raises(ValueError, match="positive and negative"):
            roc_curve(truth, [0.5, 0.5])
        with pytest.raises(ValueError, match="positive and negative"):
            rank_auc(truth, [0.5, 0.5])
    for scores in ([0.5], [0.5, 0.5, 0.5]):
        with pytest.raises(ValueError, match="differ in size"):
            roc_curve([1, 0], scores)


def test_balanced_draw():
    Y = np.zeros((1000, 3), dtype=int)
    Y[:900, 0] = 1  # common
    Y[900:980, 1] = 1  # 80 samples
    Y[980:, 2] = 1  # rare: 20 samples
    draw = balanced_draw(Y, per_affordance=50, seed=3)
    assert np.all(np.diff(draw) > 0)
    counts = Y[draw].sum(axis=0)
    assert counts.tolist() == [50, 50, 20]
    np.testing.assert_array_equal(draw, balanced_draw(Y, per_affordance=50, seed=3))
    assert not np.array_equal(draw, balanced_draw(Y, per_affordance=50, seed=4))
    with pytest.raises(ValueError, match="per_affordance"):
        balanced_draw(Y, per_affordance=0)


def test_select_model_splits_by_object():
    rng = np.random.default_rng(0)
    prototypes = rng.dirichlet(np.full(144, 0.3), size=2)
    X = np.vstack([rng.dirichlet(p * 4000 + 0.05, size=24) for p in prototypes])
    Y = np.zeros((48, 11), dtype=int)
    Y[:24, :3] = 1
    Y[24:, 5:8] = 1
    groups = np.repeat([f"o{k}" for k in range(8)], 6)
    search = select_model(X, Y, groups, param_grid={"degree": [1, 3], "nu": [0.2]}, n_splits=4)
    for train, test in search.cv.split(X, Y, groups):
        assert not set(groups[train]) & set(groups[test]), "an object in training and validation"
    assert search.best_params_["degree"] in (1, 3)
    assert search.best_score_ > 0.98  # mean S on objects never trained on (measured 0.993)
    assert search.best_estimator_.predict_inferred(X).tolist() == Y.tolist()
    with pytest.raises(ValueError, match="2 objects"):
        select_model(X, Y, np.zeros(48))


def test_rank_auc_is_the_exact_area_with_ties():
    rng = np.random.default_rng(1)
    truth = rng.integers(0, 2, size=400)
    scores = np.round(truth * 0.2 + rng.uniform(0, 0.8, size=400), 2)  # many ties
    assert rank_auc(truth, scores) == pytest.approx(roc_auc_score(truth, scores), abs=1e-12)
    assert rank_auc([1, 0], [0.5, 0.5]) == 0.5
    # Scores between two grid points: the grid curve cannot rank them, the exact area can.
    truth, scores = np.array([1, 0, 1, 0]), np.array([0.004, 0.003, 0.002, 0.001])
    assert roc_curve(truth, scores).auc == pytest.approx(0.5)
    assert rank_auc(truth, scores) == pytest.approx(0.75)
    with pytest.raises(ValueError, match="both"):
        rank_auc([1, 1], [0.2, 0.3])
    averaged = average_roc([roc_curve(truth, scores)] * 2, exact_aucs=[0.75, 0.25])
    assert averaged.auc_mean == pytest.approx(0.5) and averaged.auc_sd == pytest.approx(0.25)
    with pytest.raises(ValueError, match="exact AUCs"):
        average_roc([roc_curve(truth, scores)], exact_aucs=[0.5, 0.5])
