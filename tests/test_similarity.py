"""Paper 1's similarity S (eqs. 7-9) on cases whose values the paper's tables give."""

import numpy as np
import pytest

from affordpcl.evaluate import affordance_similarity, object_similarity, similarity

CONT3 = [1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0]  # pour_into, drop_into, stir_null
HAND5 = [0, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0]  # cut_null ... place_null


def test_perfect_and_empty_predictions():
    truth = np.array([CONT3])
    assert similarity(truth, truth * 1.0)[0] == pytest.approx(1.0)
    assert similarity(truth, np.zeros_like(truth, dtype=float))[0] == 0.0
    assert similarity(truth, np.array(HAND5, dtype=float)[None])[0] == pytest.approx(-1.0)


def test_bowl_4_of_table_2():
    """9 of 10 views predict the container block, 1 the handling block, all at confidence 1.

    The mean confidences are then 0.9 and 0.1 as in Table 2; S = 0.8 with the
    false-discovery rate (the published value) and 0.84 with fall-out.
    """
    truth = np.array([CONT3] * 10)
    scores = np.array([CONT3] * 9 + [HAND5], dtype=float)
    assert similarity(truth, scores).mean() == pytest.approx(0.8)
    assert similarity(truth, scores, negative_rate="fallout").mean() == pytest.approx(0.8375)
    groups = np.array(["bowl_4"] * 10)
    assert object_similarity(truth, scores, groups) == {"bowl_4": pytest.approx(0.8)}


def test_partial_confidence_weights_the_terms():
    truth = np.array([[1, 1, 0, 0]])
    scores = np.array([[0.5, 0.0, 0.25, 0.0]])
    # TP = {0}: avg 0.5, TPR 1/2; FP = {2}: avg 0.25, FDR 1/2, fall-out 1/2.
    assert similarity(truth, scores)[0] == pytest.approx(0.25 - 0.125)


def test_affordance_similarity_runs_down_the_columns():
    truth = np.array([[1, 0], [1, 0], [0, 1]])
    scores = np.array([[1.0, 0.0], [0.5, 0.0], [0.0, 1.0]])
    np.testing.assert_allclose(affordance_similarity(truth, scores), [0.75, 1.0])


@pytest.mark.parametrize("bad", [np.full((1, 4), 1.5), np.full((1, 4), -0.1), np.full((1, 3), 0.5)])
def test_bad_scores_are_refused(bad):
    with pytest.raises(ValueError):
        similarity(np.array([[1, 0, 1, 0]]), bad)


def test_unknown_negative_rate():
    with pytest.raises(ValueError, match="negative_rate"):
        similarity(np.array([[1, 0]]), np.array([[1.0, 0.0]]), negative_rate="fpr")


def test_sets_of_one_and_of_none():
    """The edge counts the guards of eqs. 7-9 are for: no true affordance, one prediction,
    one negative label, no negative label. Each S written out by hand."""
    cases = {
        # No true affordance, one false positive: -0.4 x FDR 1/1, or x fall-out 1/4.
        "none_true": ([[0, 0, 0, 0]], [[0.4, 0.0, 0.0, 0.0]], -0.4, -0.1),
        # Every label true: no negative, so the fall-out term is 0 (not 0/0).
        "all_true": ([[1, 1]], [[1.0, 0.0]], 0.5, 0.5),
        # One negative label, predicted at 0.5: FDR 1/2, fall-out 1/1.
        "one_negative": ([[1, 0]], [[1.0, 0.5]], 0.75, 0.5),
    }
    for name, (truth, scores, s_fdr, s_fallout) in cases.items():
        truth, scores = np.array(truth), np.array(scores)
        assert similarity(truth, scores)[0] == pytest.approx(s_fdr), name
        assert similarity(truth, scores, negative_rate="fallout")[0] == pytest.approx(s_fallout)


def test_object_similarity_averages_each_objects_own_views():
    truth = np.array([CONT3] * 4)
    scores = np.array([CONT3, HAND5, CONT3, np.zeros(11)], dtype=float)
    groups = np.array(["a", "a", "b", "c"])  # S per view: 1, -1, 1, 0
    assert object_similarity(truth, scores, groups) == {"a": 0.0, "b": 1.0, "c": 0.0}
    for bad in (groups[:-1], np.append(groups, "d")):
        with pytest.raises(ValueError, match="one entry per sample"):
            object_similarity(truth, scores, bad)


@pytest.mark.parametrize(
    "truth_shape, scores_shape",
    [((1, 4), (1, 3)), ((1, 4), (1, 5)), ((2, 4), (1, 4)), ((4,), (4,)), ((1, 2, 2), (1, 2, 2))],
)
def test_shapes_must_be_one_and_two_dimensional(truth_shape, scores_shape):
    with pytest.raises(ValueError, match="2-D of one shape"):
        similarity(np.zeros(truth_shape, dtype=int), np.zeros(scores_shape))
