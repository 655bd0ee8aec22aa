"""Input checks and preprocessing shared by the JointSVM and the baselines.

Every learner here takes descriptors X (n, d), non-negative histograms, and a
0/1 label matrix Y (n, T); it L1-normalises each histogram (docs/algorithms.md section 8.1)
so that the size of a view (how many texlet pairs it has) does not matter,
only the shape of its histogram. A label column that is constant in a
training set is valid (a balanced draw can miss an affordance entirely).
"""

from __future__ import annotations

import numpy as np
from sklearn.utils.multiclass import type_of_target
from sklearn.utils.validation import check_is_fitted, validate_data


def l1_normalise(X: np.ndarray) -> np.ndarray:
    """Each row divided by its sum; rows must be non-negative with a positive sum."""
    if np.any(X < 0):
        raise ValueError("Negative values in data: X must be non-negative histograms")
    sums = X.sum(axis=1, keepdims=True)
    if np.any(sums <= 0):
        raise ValueError("every row of X needs a positive sum (an empty histogram has no shape)")
    return X / sums


def training_data(estimator, X, Y, *, min_samples: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """(L1-normalised float64 X, int8 Y) after checking shapes, finiteness and 0/1 labels.

    Records n_features_in_ on `estimator` (scikit-learn's convention).
    """
    X, Y = validate_data(
        estimator, X, Y, multi_output=True, dtype=np.float64, y_numeric=True, reset=True
    )
    if not np.isin(Y, (0, 1)).all():
        kind = type_of_target(Y)
        if kind.startswith("continuous"):
            raise ValueError(f"Unknown label type: {kind}; Y must hold only 0 and 1")
        raise ValueError(
            "Only binary classification is supported: Y must hold only 0 and 1 in each "
            f"label column (a label indicator matrix), got values {np.unique(Y)[:10]}"
        )
    if Y.ndim != 2:
        raise ValueError(
            f"Y must be a 2-D 0/1 label matrix (n_samples, n_labels), got shape {Y.shape}"
        )
    if len(X) < min_samples:
        raise ValueError(
            f"{type(estimator).__name__} needs at least {min_samples} training "
            f"samples, got n_samples = {len(X)}"
        )
    if X.shape[1] < 2:
        raise ValueError(
            f"X has {X.shape[1]} feature(s): an L1-normalised histogram of one bin is the "
            "same for every sample"
        )
    return l1_normalise(X), Y.astype(np.int8)


def prediction_data(estimator, X, attribute: str) -> np.ndarray:
    """L1-normalised float64 X for a fitted estimator (checks its feature count)."""
    check_is_fitted(estimator, attribute)
    return l1_normalise(validate_data(estimator, X, dtype=np.float64, reset=False))
