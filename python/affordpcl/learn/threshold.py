"""The confidence threshold a fitted model carries: paper 1 reads 0.03 off its ROC (Fig. 3e);
a JointSVM picks its own from the ROC of held-out confidences (docs/algorithms.md section 9.6).
"""

from __future__ import annotations

import numpy as np
from sklearn.metrics import roc_curve


def roc_threshold(Y: np.ndarray, confidences: np.ndarray) -> float:
    """The confidence threshold at the ROC point of largest Youden's J = TPR - FPR over all
    pooled (sample, label) pairs: the point farthest above the chance diagonal.

    Confidences of 0 mean "not predicted", so only positive thresholds are candidates (a
    threshold of 0 would predict every label); among equal J the highest threshold wins. With no
    positive confidence or no positive or negative pair the ROC has no point to pick, and
    the threshold is the smallest positive confidence value representable (predict exactly
    the labels with a positive confidence).
    """
    truth = np.asarray(Y).ravel().astype(bool)
    scores = np.asarray(confidences, dtype=np.float64).ravel()
    fallback = float(np.finfo(np.float64).tiny)
    if truth.all() or not truth.any() or not (scores > 0).any():
        return fallback
    fpr, tpr, thresholds = roc_curve(truth, scores, drop_intermediate=False)
    usable = np.isfinite(thresholds) & (thresholds > 0)
    if not usable.any():
        return fallback
    youden = np.where(usable, tpr - fpr, -np.inf)
    return float(thresholds[int(np.argmax(youden))])
