"""Hyper-parameter selection for the JointSVM by cross-validation grouped by object."""
from __future__ import annotations

import numpy as np
from sklearn.model_selection import GridSearchCV, GroupKFold

from .joint_svm import JointSVM

#: The grid of ALGORITHMS.md 1.7 without its optional half steps.
DEFAULT_GRID = {"degree": [1, 2, 3, 4, 5], "coef0": [0.0, 0.5, 1.0],
                "nu": [0.05, 0.1, 0.2, 0.4, 0.8]}


def select_model(X, Y, groups, *, param_grid=None, n_splits: int = 5, n_jobs: int = 1,
                 base: JointSVM | None = None) -> GridSearchCV:
    """Grid search over JointSVM parameters, folds split by object (no object is in
    both a training and a validation fold), criterion the mean similarity S.

    Returns the fitted GridSearchCV: `best_estimator_` is refitted on all data.
    """
    groups = np.asarray(groups)
    distinct = len(np.unique(groups))
    if distinct < 2:
        raise ValueError("model selection needs samples of at least 2 objects (groups)")
    search = GridSearchCV(base if base is not None else JointSVM(),
                          DEFAULT_GRID if param_grid is None else param_grid,
                          cv=GroupKFold(n_splits=min(n_splits, distinct)), n_jobs=n_jobs,
                          error_score="raise")
    return search.fit(X, Y, groups=groups)
