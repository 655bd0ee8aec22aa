"""Training-set selection: hyper-parameters of the JointSVM by cross-validation grouped by
object (`select_model`), and paper 1's balanced draw of training views (`balanced_draw`).

Parallel fits run in threads, not processes: LIBSVM and BLAS release the GIL,
so threads use the cores as well, while sharing the training data instead of
copying it into every worker, and a tqdm bar can count finished fits directly
(a score call ticks it; processes could not). The final refit is not counted. Inside
`affordpcl.parallel.on_cluster` the fits go to the Dask cluster instead.
"""

from __future__ import annotations

import numpy as np
from sklearn.model_selection import GridSearchCV, GroupKFold, ParameterGrid
from tqdm.auto import tqdm

from ..parallel import joblib_backend
from .joint_svm import JointSVM

#: The grid of docs/algorithms.md section 12.4. The early design proposed degree 1-5 and
#: coef0 in {0, 0.5, 1}. On L1-normalised histograms <x, x'> is ~0.01, so coef0 >= 0.5
#: flattens the normalised kernel (the model then predicts the commonest label vector),
#: while higher degrees of the cosine keep improving it. Hence higher degrees and coef0 near
#: the scale of <x, x'>. The per-affordance calibration of eq. 3 (a flag; the paper fits one
#: scalar gamma, mu) raised leave-one-object-out S on the built-in corpus at every degree:
#: both are in the grid, 140 points. The measurements: docs/decisions.md#d-coef0,
#: #d-degree and #d-calibration.
DEFAULT_GRID = {
    "degree": [1, 2, 3, 5, 10, 20, 40],
    "coef0": [0.0, 0.01],
    "nu": [0.05, 0.1, 0.2, 0.4, 0.8],
    "calibration": ["scalar", "per_affordance"],
}


class _CountingScorer:
    """The estimator's own score (mean similarity S), ticking a progress bar (None: none, for
    fits on a cluster's workers, whose ticks could not reach it)."""

    def __init__(self, bar):
        self.bar = bar

    def __call__(self, estimator, X, Y):
        value = estimator.score(X, Y)
        if self.bar is not None:
            self.bar.update(1)
        return value


def select_model(
    X,
    Y,
    groups,
    *,
    param_grid=None,
    n_splits: int = 5,
    n_jobs: int = 1,
    base=None,
    progress: bool = True,
) -> GridSearchCV:
    """Grid search over estimator parameters, folds split by object (no object is in
    both a training and a validation fold), criterion the mean similarity S.

    Parameters
    ----------
    X, Y, groups : descriptors (n, d), 0/1 labels (n, T), object id of each view (n,).
    param_grid : dict or list of dicts, default DEFAULT_GRID (140 points).
    n_splits : int, default 5; GroupKFold folds (fewer when there are fewer objects).
    n_jobs : int, default 1; fits in parallel threads (-1: all cores). Each fit holds its
        own n_train x n_train matrix Q (8 n_train^2 bytes).
    base : estimator, default JointSVM(); any estimator of this package (baselines too).
    progress : bool, default True; tqdm bar over the fits.

    Returns the fitted GridSearchCV: `best_estimator_` is refitted on all data.
    A grid point whose fit fails gets score NaN (with scikit-learn's FitFailedWarning)
    and ranks last; if every fit fails, scikit-learn raises a ValueError with the errors.
    """
    groups = np.asarray(groups)
    if groups.shape != (len(X),):
        raise ValueError(
            f"groups must have one entry per sample, got shape {groups.shape} for {len(X)} samples"
        )
    distinct = len(np.unique(groups))
    if distinct < 2:
        raise ValueError("model selection needs samples of at least 2 objects (groups)")
    grid = DEFAULT_GRID if param_grid is None else param_grid
    folds = min(n_splits, distinct)
    with tqdm(
        total=len(ParameterGrid(grid)) * folds,
        desc="model selection",
        unit="fit",
        disable=not progress,
        leave=False,
    ) as bar:
        with joblib_backend("threading") as remote:
            search = GridSearchCV(
                base if base is not None else JointSVM(),
                grid,
                scoring=_CountingScorer(None if remote else bar),
                cv=GroupKFold(n_splits=folds),
                n_jobs=-1 if remote else n_jobs,
                error_score=np.nan,
            )
            search.fit(X, Y, groups=groups)
        bar.update(bar.total - bar.n)  # failed fits are never scored: count them at the end
    return search


def balanced_draw(Y, *, per_affordance: int = 50, seed: int = 0) -> np.ndarray:
    """Indices of a balanced training draw: for every affordance, `per_affordance`
    samples drawn uniformly (without replacement) among those that have it; the
    union, deduplicated and sorted. Co-occurring labels make some affordances
    exceed the count; an affordance with fewer samples contributes all of them.
    """
    Y = np.asarray(Y)
    if Y.ndim != 2 or not np.isin(Y, (0, 1)).all():
        raise ValueError("Y must be a 2-D 0/1 label matrix")
    if (
        isinstance(per_affordance, bool)
        or int(per_affordance) != per_affordance
        or per_affordance < 1
    ):
        raise ValueError(f"per_affordance must be a positive integer, got {per_affordance!r}")
    rng = np.random.default_rng(seed)
    chosen = []
    for t in range(Y.shape[1]):
        having = np.flatnonzero(Y[:, t])
        take = min(int(per_affordance), len(having))
        chosen.append(rng.choice(having, size=take, replace=False))
    return np.unique(np.concatenate(chosen)) if chosen else np.empty(0, dtype=np.int64)
