"""The face every affordance learner here shows the evaluation code.

`fit(X, Y)` with Y (n, T) in {0, 1}; `predict_confidence(X)` -> (n, T) scores
in [0, 1] (0 = not predicted: paper 1's output, what S is computed from);
`predict_scores(X)` -> (n, T) presence scores in [0, 1] for every affordance,
predicted or not (what ranks objects by one affordance: a planner looking for a
replacement, a per-affordance ROC). From the confidences, shared here so that
the JointSVM and the baselines cannot drift apart: `predict(X, threshold)` and
`score(X, Y)` = mean similarity S (the criterion of grouped model selection).
"""

from __future__ import annotations

import numpy as np
from sklearn.utils.validation import check_is_fitted


class ConfidenceMixin:
    """predict, score and scikit-learn tags from a subclass's predict_confidence; a
    subclass also defines predict_scores."""

    def predict(self, X, threshold: float = 0.5) -> np.ndarray:
        """Affordances whose score reaches `threshold` (and is > 0), as a 0/1 matrix (n, T)."""
        if not 0 <= threshold <= 1:
            raise ValueError(f"threshold must be in [0, 1], got {threshold!r}")
        scores = self.predict_confidence(X)
        return ((scores >= threshold) & (scores > 0)).astype(np.int64)

    def score(self, X, y) -> float:
        """Mean similarity S (P1 eq. 7, false-discovery reading) of the confidences against
        the 0/1 label matrix y."""
        from ..evaluate.similarity import similarity

        return float(similarity(y, self.predict_confidence(X)).mean())

    @property
    def classes_(self) -> list:
        """scikit-learn's multi-label convention: the classes [0, 1] of every label column."""
        check_is_fitted(self, "n_labels_")
        return [np.array([0, 1]) for _ in range(self.n_labels_)]

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        tags.target_tags.single_output = False
        tags.target_tags.required = True
        tags.input_tags.positive_only = True
        if tags.classifier_tags is not None:  # a ClassifierMixin learner: 0/1 label columns
            tags.classifier_tags.multi_class = False
            tags.classifier_tags.multi_label = True
        return tags
