"""Paper 1's evaluation protocols on synthetic view sets with known answers."""

import json
from types import SimpleNamespace

import numpy as np
import pytest
from sklearn.metrics import roc_auc_score

from affordpcl.corpus import AFFORDANCES
from affordpcl.evaluate import compare_training_sets, leave_one_object_out, train_test
from affordpcl.evaluate.plots import write_plots
from affordpcl.evaluate.protocols import leave_one_object_out_draws
from affordpcl.evaluate.tables import all_tables
from affordpcl.learn import JointSVM

T = len(AFFORDANCES)
# Three families with the label blocks of paper 1's Table 2.
FAMILIES = {
    "bowl": [1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0],
    "knife": [0, 0, 0, 1, 1, 1, 1, 1, 0, 1, 1],
    "bottle": [0, 0, 0, 1, 1, 1, 1, 1, 1, 0, 0],
}


def views(objects_per_family=3, views_per_object=6, seed=0, prefix=""):
    """A view set whose descriptor is [labels (11) | object number | family-shaped histogram]:
    oracles read the labels, JointSVM learns from the (separable) histogram part."""
    rng = np.random.default_rng(seed)
    X, Y, groups, categories = [], [], [], []
    for k, (family, labels) in enumerate(FAMILIES.items()):
        shape = np.full(48, 0.2)
        shape[16 * k : 16 * (k + 1)] = 1.0
        for o in range(objects_per_family):
            number = k * objects_per_family + o
            for _ in range(views_per_object):
                X.append([*labels, number, *(shape + rng.uniform(0, 0.3, 48))])
                Y.append(labels)
                groups.append(f"{prefix}{family}_{o}")
                categories.append(family)
    return SimpleNamespace(
        X=np.array(X),
        Y=np.array(Y, dtype=np.uint8),
        groups=np.array(groups),
        categories=np.array(categories),
    )


class Oracle:
    """Perfect predictor: the labels are in the descriptor."""

    def fit(self, X, Y):
        return self

    def predict_confidence(self, X):
        return np.asarray(X)[:, :T].astype(float)


class Constant:
    """Predicts the bowl block with confidence 0.5 for every view."""

    def fit(self, X, Y):
        return self

    def predict_confidence(self, X):
        return np.tile(np.array(FAMILIES["bowl"]) * 0.5, (len(X), 1))


class NeverSeesTheTestObject:
    """Fails the prediction if any test view's object was among the training views."""

    def fit(self, X, Y):
        self.trained_on = set(np.asarray(X)[:, T].astype(int))
        return self

    def predict_confidence(self, X):
        tested = set(np.asarray(X)[:, T].astype(int))
        assert not tested & self.trained_on, f"trained on test objects {tested & self.trained_on}"
        return np.asarray(X)[:, :T].astype(float)


def test_perfect_predictor_gives_similarity_and_auc_one():
    result = train_test(
        views(), views(seed=1, prefix="t"), estimator=Oracle, runs=3, progress=False
    )
    assert result.mean_similarity == pytest.approx(1.0)
    assert all(s == pytest.approx(1.0) for s in result.object_similarity.values())
    np.testing.assert_allclose(result.affordance_similarity, 1.0)
    assert result.roc.auc_mean == pytest.approx(1.0) and result.roc.auc_sd == pytest.approx(0.0)
    assert result.affordance_auc_mean == pytest.approx(1.0)
    rows, columns, fractions = result.family_confusion
    assert rows == columns == sorted(FAMILIES)  # every family recognised as itself
    np.testing.assert_allclose(fractions, np.eye(3))


def test_constant_predictor_gives_the_computable_similarity():
    test = views(seed=1)
    result = train_test(views(), test, estimator=Constant, runs=2, progress=False)
    # bowl: all 3 true labels predicted at 0.5 -> S = 0.5; knife and bottle: the 3 predicted
    # labels are all false (FDR = 1) and none of their labels is found -> S = -0.5.
    for object_id, s in result.object_similarity.items():
        assert s == pytest.approx(0.5 if object_id.startswith("bowl") else -0.5)
    assert result.mean_similarity == pytest.approx((0.5 - 0.5 - 0.5) / 3)
    # Fall-out reading: knife has 4 negatives, 3 of them predicted; bottle 5 and 3.
    fallout = train_test(
        views(), test, estimator=Constant, runs=1, negative_rate="fallout", progress=False
    )
    assert fallout.object_similarity["knife_0"] == pytest.approx(-0.5 * 3 / 4)
    assert fallout.object_similarity["bottle_0"] == pytest.approx(-0.5 * 3 / 5)
    # Affordance-wise: pour_into is predicted (0.5) for every view, right for the bowls only:
    # S = 0.5 * 1 - 0.5 * 2/3; cut_null is never predicted: S = 0.
    assert result.affordance_similarity[0] == pytest.approx(0.5 - 0.5 * 2 / 3)
    assert result.affordance_similarity[3] == pytest.approx(0.0)
    # The threshold grid holds every distinct score, so the curve is the exact ROC.
    scores = Constant().predict_confidence(test.X)
    assert result.roc.auc_mean == pytest.approx(roc_auc_score(test.Y.ravel(), scores.ravel()))
    assert result.category_similarity == pytest.approx({"bottle": -0.5, "bowl": 0.5, "knife": -0.5})
    # Mean confidences per object (Table 2's cells).
    np.testing.assert_allclose(
        result.object_confidence["knife_1"], np.array(FAMILIES["bowl"]) * 0.5
    )


class Probabilities:
    """0.9 on the true labels, 0.3 on the others: no score is 0, as with the baselines."""

    def fit(self, X, Y):
        return self

    def predict_confidence(self, X):
        return np.where(np.asarray(X)[:, :T] > 0, 0.9, 0.3)


def test_min_confidence_turns_probabilities_into_predictions():
    test = views(seed=1)
    raw = train_test(views(), test, estimator=Probabilities, runs=1, progress=False)
    decided = train_test(
        views(), test, estimator=Probabilities, runs=1, min_confidence=0.5, progress=False
    )
    # Without a decision every affordance is predicted: the bowl's 8 false ones cost 0.3 * 8/11.
    assert raw.object_similarity["bowl_0"] == pytest.approx(0.9 - 0.3 * 8 / 11)
    assert decided.mean_similarity == pytest.approx(0.9)
    # Scores above the decision threshold, hence the ROC above it, are unchanged.
    np.testing.assert_allclose(
        decided.roc.mean.tpr[decided.thresholds > 0.5], raw.roc.mean.tpr[raw.thresholds > 0.5]
    )


def test_leave_one_object_out_never_trains_on_the_test_object():
    data = views()
    for obj, _, drawn in leave_one_object_out_draws(data, runs=3, per_affordance=5, seed=4):
        assert not np.any(data.groups[drawn] == obj)
        assert len(drawn) > 0
    # And end to end: the spy estimator fails if a test object was trained on.
    result = leave_one_object_out(
        data, estimator=NeverSeesTheTestObject, runs=2, per_affordance=5, progress=False
    )
    assert result.protocol == "leave_one_object_out"
    assert result.mean_similarity == pytest.approx(1.0)
    assert sorted(result.object_ids) == sorted(set(data.groups))


def test_a_failing_spy_would_be_caught():
    """The spy really detects training on the test object (so the test above can fail)."""
    data = views()
    with pytest.raises(AssertionError, match="trained on test objects"):
        train_test(data, data, estimator=NeverSeesTheTestObject, runs=1, progress=False)


def _histograms(data):
    return SimpleNamespace(
        X=data.X[:, T + 1 :], Y=data.Y, groups=data.groups, categories=data.categories
    )


def test_jointsvm_runs_are_seeded_and_independent_of_jobs():
    data = _histograms(views(views_per_object=8))
    args = dict(runs=3, per_affordance=6, progress=False)
    a = leave_one_object_out(data, seed=5, **args)
    b = leave_one_object_out(data, seed=5, n_jobs=2, **args)
    c = leave_one_object_out(data, seed=6, **args)
    np.testing.assert_array_equal(a.confidences, b.confidences)
    assert not np.array_equal(a.confidences, c.confidences)
    # Separable families: JointSVM finds every object's block (S > 0 for each object).
    assert min(a.object_similarity.values()) > 0
    assert a.roc.auc_mean > 0.95


def test_estimator_instances_are_cloned_per_fit():
    data = _histograms(views())
    model = JointSVM(degree=2)
    result = train_test(data, data, estimator=model, runs=2, per_affordance=4, progress=False)
    assert not hasattr(model, "dual_coef_")  # the caller's instance is never fitted
    assert result.info["train_draw_sizes"][0] <= 4 * T


def test_json_schema_and_undefined_auc():
    test = views(seed=2)
    keep = test.categories != "bottle"  # no view has pour_from
    test = SimpleNamespace(**{k: getattr(test, k)[keep] for k in vars(test)})
    result = train_test(views(), test, estimator=Oracle, runs=2, progress=False)
    payload = json.loads(json.dumps(result.to_json()))
    assert set(payload) >= {"objects", "affordances", "mean_similarity", "auc"}
    for entry in payload["objects"].values():
        assert isinstance(entry["similarity"], float)
        assert set(entry["confidence"]) == set(AFFORDANCES)
    assert set(payload["affordances"]) == set(AFFORDANCES)
    assert payload["affordances"]["pour_from"]["auc"] is None
    assert payload["auc"]["undefined_affordances"] == ["pour_from"]
    assert payload["affordances"]["pour_into"]["auc"] == pytest.approx(1.0)
    assert set(payload["auc"]) >= {"mean", "sd"}


def test_scenarios_tables_and_plots(tmp_path):
    results = compare_training_sets(
        {"a": views(), "b": views(seed=3)},
        views(seed=1, prefix="t"),
        estimator=Constant,
        runs=2,
        test_leave_one_out=True,
        progress=False,
    )
    assert list(results) == ["test (leave-one-out)", "a", "b", "a+b"]
    merged = results["a+b"]
    assert merged.info["n_train_objects"] == 18  # equal ids of a and b kept apart
    text = all_tables(results)
    assert "object-wise similarity" in text and "tbowl_0" in text and "a+b" in text
    paths = write_plots(tmp_path, results)
    assert len(paths) == 16  # ROC, per-affordance ROC, confusion, reliability per scenario
    assert all((tmp_path / p).stat().st_size > 5000 for p in paths)


@pytest.mark.parametrize(
    "bad, message",
    [
        (dict(runs=0), "runs"),
        (dict(per_affordance=0), "per_affordance"),
        (dict(negative_rate="x"), "negative_rate"),
        (dict(estimator=3), "estimator"),
        (dict(min_confidence=1.0), "min_confidence"),
    ],
)
def test_bad_protocol_arguments(bad, message):
    with pytest.raises((ValueError, TypeError), match=message):
        train_test(views(), views(), **{"progress": False, **bad})


def test_mismatched_view_sets():
    short = views()
    short.X = short.X[:, :20]
    with pytest.raises(ValueError, match="differ in size"):
        train_test(views(), short, estimator=Oracle, progress=False)
    with pytest.raises(TypeError, match="view set"):
        train_test(object(), views(), progress=False)


class RanksButNeverInfers:
    """Infers nothing (confidences all 0) but its presence scores rank every label perfectly:
    the per-affordance ROC must rank the scores, paper 1's confidence AUC stays at chance."""

    def fit(self, X, Y):
        return self

    def predict_confidence(self, X):
        return np.zeros((len(X), T))

    def predict_scores(self, X):
        return 0.1 + 0.8 * np.asarray(X)[:, :T].astype(float)


def test_per_affordance_auc_ranks_the_presence_scores():
    result = train_test(
        views(), views(seed=1, prefix="t"), estimator=RanksButNeverInfers, runs=2, progress=False
    )
    assert result.affordance_auc_mean == pytest.approx(1.0)
    assert result.affordance_confidence_auc_mean == pytest.approx(0.5)
    assert result.mean_similarity == 0.0  # S is computed from the confidences
    payload = result.to_json()
    assert payload["affordances"]["pour_into"]["auc"] == pytest.approx(1.0)
    assert payload["affordances"]["pour_into"]["auc_confidence"] == pytest.approx(0.5)
    assert payload["auc"]["per_affordance_confidence_mean"] == pytest.approx(0.5)
    loo = leave_one_object_out(views(), estimator=RanksButNeverInfers, runs=1, progress=False)
    assert loo.affordance_auc_mean == pytest.approx(1.0)
    # A learner without predict_scores is ranked by its confidences.
    oracle = train_test(views(), views(seed=1), estimator=Oracle, runs=1, progress=False)
    assert oracle.affordance_confidence_auc == {
        a: r.auc_mean for a, r in oracle.affordance_roc.items()
    }


def test_subset_keeps_the_runs_of_the_chosen_objects():
    result = train_test(
        views(), views(seed=1, prefix="t"), estimator=Constant, runs=2, progress=False
    )
    chosen = [g for g in result.object_ids if g.startswith("tbowl")]
    part = result.subset(chosen + ["not_tested"], name="bowls")
    assert part.name == "bowls" and part.object_ids == chosen and part.runs == 2
    assert part.object_similarity == {g: result.object_similarity[g] for g in chosen}
    assert part.mean_similarity == pytest.approx(0.5)
    with pytest.raises(ValueError, match="none of the given objects"):
        result.subset(["not_tested"])
