"""Paper 1's evaluation protocols (section 4.3, docs/algorithms.md section 12): train/test and
leave-one-object-out, each repeated over `runs` fresh balanced training draws.

Design decisions:

* A run is one balanced draw (`balanced_draw`, 50 views per affordance) from
  the training views, one fit, one prediction of the test views; the paper's
  20 runs are what its grey ROC curves and AUC sd come from.
* Leave-one-object-out: a fold is one object; its training pool is every view
  of every *other* object, selected by object id before the draw, so the test
  object cannot be trained on whatever the draw does. Every (fold, run) pair
  gets its own draw; the confidences of all folds of a run form one full
  prediction of the set, which is what the run's ROC curve pools.
* Seeds of all (fold, run) draws come from one `SeedSequence(seed)` before any
  work starts, so results do not depend on `n_jobs` or on the order joblib
  finishes the jobs in.
* Every fit and prediction runs with one BLAS thread, in this process (`n_jobs=1`)
  as in a worker or on a cluster (`parallel.run_tasks`), so results are identical for any
  `n_jobs` and wherever they ran.
* The estimator is anything with `fit(X, Y)` and `predict_confidence(X)`
  returning (n, T) scores in [0, 1], and optionally `predict_scores(X)`
  (presence scores, which the per-affordance ROC ranks; without it the
  confidences are ranked): an instance (cloned afresh for each fit,
  scikit-learn style), a class or a factory called with no argument. Default JointSVM.
* Inputs are view sets: `corpus.ViewSet`s, or any object with `.X` (n, D),
  `.Y` (n, T) 0/1, `.groups` (n,) object ids and `.categories` (n,), taken
  as a ViewSet (`ViewSet.coerce`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from joblib import delayed
from sklearn.base import clone

from ..corpus.view_set import ViewSet
from ..learn.selection import balanced_draw
from ..parallel import run_tasks
from .results import EvaluationResult, label_profiles
from .roc import DEFAULT_THRESHOLDS


def _view_set(views, what: str) -> ViewSet:
    """`views` as a validated ViewSet with at least one view and finite descriptors."""
    views = ViewSet.coerce(views, what)
    if len(views) == 0:
        raise ValueError(f"{what} holds no views")
    if not np.isfinite(views.X).all():
        raise ValueError(f"{what}: X holds non-finite descriptors")
    return views


def estimator_factory(estimator):
    """A no-argument callable making a fresh unfitted estimator (see module docstring)."""
    if estimator is None:
        from ..learn import JointSVM

        return JointSVM
    if isinstance(estimator, type):
        return estimator
    if hasattr(estimator, "fit") and hasattr(estimator, "predict_confidence"):
        # safe=False: an estimator without get_params is deep-copied instead.
        return lambda: clone(estimator, safe=False)
    if callable(estimator):
        return estimator
    raise TypeError(
        f"estimator must have fit and predict_confidence, or be a factory; got "
        f"{type(estimator).__name__}"
    )


def _fit_predict(factory, train, rows, X_test, min_confidence) -> np.ndarray:
    """Fit on the views `rows` of `train` (a ViewSet), predict X_test: (2, n, T), the
    confidences (below `min_confidence` set to 0) and the presence scores. The whole
    training set and indices are passed rather than a copy of the draw: joblib
    memory-maps large arrays once instead of pickling thousands of draws."""
    model = factory()
    model.fit(train.X[rows], train.Y[rows])
    expected = (len(X_test), train.Y.shape[1])
    confidences = np.asarray(model.predict_confidence(X_test), dtype=np.float64)
    if confidences.shape != expected:
        raise ValueError(
            f"predict_confidence returned shape {confidences.shape}, expected {expected}"
        )
    scores = (
        confidences
        if not hasattr(model, "predict_scores")
        else np.asarray(model.predict_scores(X_test), dtype=np.float64)
    )
    if scores.shape != expected:
        raise ValueError(f"predict_scores returned shape {scores.shape}, expected {expected}")
    return np.stack([np.where(confidences >= min_confidence, confidences, 0.0), scores])


def _check_protocol(runs, per_affordance, negative_rate, min_confidence):
    if not 0 <= min_confidence < 1:
        raise ValueError(f"min_confidence must be in [0, 1), got {min_confidence!r}")
    if isinstance(runs, bool) or int(runs) != runs or runs < 1:
        raise ValueError(f"runs must be a positive integer, got {runs!r}")
    if negative_rate not in ("fdr", "fallout"):
        raise ValueError(f"negative_rate must be 'fdr' or 'fallout', got {negative_rate!r}")
    balanced_draw(np.zeros((1, 1), dtype=np.uint8), per_affordance=per_affordance)  # validates


def train_test(
    train,
    test,
    *,
    estimator=None,
    runs: int = 20,
    per_affordance: int = 50,
    seed: int = 0,
    name: str = "train",
    negative_rate: str = "fdr",
    thresholds=DEFAULT_THRESHOLDS,
    min_confidence: float = 0.0,
    n_jobs: int = 1,
    progress: bool = True,
) -> EvaluationResult:
    """Train on balanced draws from `train`, predict every view of `test`, `runs` times.

    Parameters
    ----------
    train, test : view sets (see module docstring); the test objects should be
        objects the training set does not contain (the caller's responsibility:
        ids of different corpora may coincide by accident). Test objects listed
        in ``test.meta["unseen"]`` (`corpus_views(unseen="skip")`) are scored as
        objects nothing was predicted for.
    estimator : None (JointSVM()), an estimator instance (cloned per fit) or a factory.
    runs : int, default 20; independent balanced draws.
    per_affordance : int, default 50; views drawn per affordance (`balanced_draw`).
    seed : int, default 0; all draws derive from it.
    name : str, the scenario's name in tables, JSON and plots.
    negative_rate : "fdr" (default, reproduces paper 1's tables) or "fallout".
    thresholds : ROC thresholds in [0, 1], default 101 evenly spaced.
    min_confidence : float in [0, 1), default 0; scores below it count as not
        predicted (set to 0). The JointSVM predicts zeros itself; learners whose
        probabilities are never 0 (the baselines) need their decision threshold
        here, or S counts all 11 affordances as predicted.
    n_jobs : int, default 1; runs fitted in parallel by joblib (-1: all cores).
    progress : bool, default True; tqdm bar over runs.
    """
    _check_protocol(runs, per_affordance, negative_rate, min_confidence)
    train_v, test_v = _view_set(train, "training set"), _view_set(test, "test set")
    if train_v.X.shape[1] != test_v.X.shape[1] or train_v.Y.shape[1] != test_v.Y.shape[1]:
        raise ValueError(
            f"training and test descriptors or labels differ in size: "
            f"{train_v.X.shape[1]}/{train_v.Y.shape[1]} vs "
            f"{test_v.X.shape[1]}/{test_v.Y.shape[1]}"
        )
    factory = estimator_factory(estimator)
    seeds = np.random.SeedSequence(seed).generate_state(runs)
    draws = [balanced_draw(train_v.Y, per_affordance=per_affordance, seed=int(s)) for s in seeds]
    jobs = (delayed(_fit_predict)(factory, train_v, d, test_v.X, min_confidence) for d in draws)
    confidences, scores = np.array(
        run_tasks(
            jobs,
            total=runs,
            n_jobs=n_jobs,
            progress=progress,
            description=f"{name}: runs",
            leave=False,
        )
    ).swapaxes(0, 1)
    return EvaluationResult(
        name,
        "train_test",
        test_v.Y,
        test_v.groups,
        test_v.categories,
        confidences,
        label_profiles(
            np.concatenate([train_v.Y, test_v.Y]),
            np.concatenate([train_v.categories, test_v.categories]),
        ),
        np.sort(np.asarray(thresholds, dtype=np.float64)),
        negative_rate,
        info={
            "seed": seed,
            "per_affordance": per_affordance,
            "min_confidence": min_confidence,
            "n_train_views": len(train_v.X),
            "n_train_objects": len(set(train_v.groups)),
            "train_draw_sizes": [len(d) for d in draws],
        },
        scores=scores,
        unseen=dict(test_v.meta.get("unseen", {})),
    )


def leave_one_object_out_draws(views, *, runs: int = 20, per_affordance: int = 50, seed: int = 0):
    """[(object id, run, training indices)] of leave-one-object-out: the training views of
    each fold are drawn only from the views of the other objects."""
    v = _view_set(views, "view set")
    objects = sorted(set(v.groups))
    if len(objects) < 2:
        raise ValueError("leave-one-object-out needs at least 2 objects")
    seeds = np.random.SeedSequence(seed).generate_state(runs * len(objects))
    folds = []
    for k, obj in enumerate(objects):
        pool = np.flatnonzero(v.groups != obj)  # never the test object, by construction
        for run in range(runs):
            drawn = pool[
                balanced_draw(
                    v.Y[pool], per_affordance=per_affordance, seed=int(seeds[k * runs + run])
                )
            ]
            folds.append((obj, run, drawn))
    return folds


def leave_one_object_out(
    views,
    *,
    estimator=None,
    runs: int = 20,
    per_affordance: int = 50,
    seed: int = 0,
    name: str = "leave-one-object-out",
    negative_rate: str = "fdr",
    thresholds=DEFAULT_THRESHOLDS,
    min_confidence: float = 0.0,
    n_jobs: int = 1,
    progress: bool = True,
) -> EvaluationResult:
    """Each object in turn is the test object, trained on balanced draws from the others
    (paper 1's "Kitchen set" scenario). Parameters as in `train_test`; the bar counts
    (fold, run) fits, and joblib parallelises over them."""
    _check_protocol(runs, per_affordance, negative_rate, min_confidence)
    v = _view_set(views, "view set")
    factory = estimator_factory(estimator)
    folds = leave_one_object_out_draws(v, runs=runs, per_affordance=per_affordance, seed=seed)
    jobs = (
        delayed(_fit_predict)(factory, v, drawn, v.X[v.groups == obj], min_confidence)
        for obj, _, drawn in folds
    )
    predictions = run_tasks(
        jobs,
        total=len(folds),
        n_jobs=n_jobs,
        progress=progress,
        description=f"{name}: folds x runs",
        leave=False,
    )
    confidences, scores = np.zeros((2, runs) + v.Y.shape)
    for (obj, run, _), predicted in zip(folds, predictions):
        confidences[run, v.groups == obj], scores[run, v.groups == obj] = predicted
    return EvaluationResult(
        name,
        "leave_one_object_out",
        v.Y,
        v.groups,
        v.categories,
        confidences,
        label_profiles(v.Y, v.categories),
        np.sort(np.asarray(thresholds, dtype=np.float64)),
        negative_rate,
        info={
            "seed": seed,
            "per_affordance": per_affordance,
            "min_confidence": min_confidence,
            "n_train_views": len(v.X),
            "n_train_objects": len(set(v.groups)) - 1,
            "mean_train_draw_size": float(np.mean([len(d) for *_, d in folds])),
        },
        scores=scores,
    )


def compare_training_sets(
    train_sets: Mapping,
    test=None,
    *,
    merged: bool = True,
    test_leave_one_out: bool = False,
    **protocol,
) -> dict:
    """Paper 1's training scenarios (Tables 3 and 4): {scenario name: EvaluationResult}.

    train_sets : {name: view set}, each a separate scenario tested on `test`.
    test : the test view set; None runs leave-one-object-out on each training set
        instead (and on the merged set).
    merged : bool, default True; with two or more training sets, also the scenario
        trained on all of them ("a+b+c", object ids prefixed by their set's name).
    test_leave_one_out : bool, default False; also the scenario that trains on the
        test set itself, leaving each object out (the paper's "Kitchen set" column).
    protocol : keyword arguments of `train_test` / `leave_one_object_out` (runs, seed, ...).
    """
    if not train_sets and not (test is not None and test_leave_one_out):
        raise ValueError("compare_training_sets needs at least one training set")
    scenarios = dict(train_sets)
    if merged and len(train_sets) > 1:
        scenarios["+".join(train_sets)] = ViewSet.merge(train_sets)
    results = {}
    if test is not None and test_leave_one_out:
        results["test (leave-one-out)"] = leave_one_object_out(
            test, name="test (leave-one-out)", **protocol
        )
    for name, views in scenarios.items():
        results[name] = (
            leave_one_object_out(views, name=name, **protocol)
            if test is None
            else train_test(views, test, name=name, **protocol)
        )
    return results
