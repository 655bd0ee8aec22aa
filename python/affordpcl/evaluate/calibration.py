"""Calibration of confidences: a reliability table and the expected calibration error (ECE).

A confidence c is calibrated when, among the (view, affordance) pairs given c, a fraction c
has the affordance. Pairs are binned by confidence into equal-width bins on [0, 1] (the last
bin closed); ECE = sum_b (n_b / N) |fraction positive_b - mean confidence_b|. Paper 1's
confidence is 0 wherever an affordance is not inferred, so the first bin holds those pairs
and its fraction positive is the rate at which the learner misses an affordance outright.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DEFAULT_BINS = 10


@dataclass(frozen=True)
class Reliability:
    """Per bin: `edges` (bins + 1,), `counts`, `mean_confidence`, `fraction_positive` (NaN in
    empty bins), and the expected calibration error `ece` over the non-empty bins."""

    edges: np.ndarray
    counts: np.ndarray
    mean_confidence: np.ndarray
    fraction_positive: np.ndarray
    ece: float

    def to_json(self) -> dict:
        filled = self.counts > 0
        return {
            "ece": self.ece,
            "edges": self.edges.tolist(),
            "counts": self.counts.tolist(),
            "mean_confidence": [
                float(v) if f else None for v, f in zip(self.mean_confidence, filled)
            ],
            "fraction_positive": [
                float(v) if f else None for v, f in zip(self.fraction_positive, filled)
            ],
        }


def reliability(y_true, confidences, *, bins: int = DEFAULT_BINS) -> Reliability:
    """The reliability table of confidences in [0, 1] against 0/1 truth of the same shape
    (any shape: every entry is one pair)."""
    truth = np.asarray(y_true, dtype=np.float64).ravel()
    scores = np.asarray(confidences, dtype=np.float64).ravel()
    if truth.shape != scores.shape or truth.size == 0:
        raise ValueError("truth and confidences need the same, non-empty shape")
    if not np.isfinite(scores).all() or scores.min() < 0 or scores.max() > 1:
        raise ValueError("confidences must be finite and in [0, 1]")
    if int(bins) != bins or bins < 1:
        raise ValueError(f"bins must be a positive integer, got {bins!r}")
    edges = np.linspace(0.0, 1.0, int(bins) + 1)
    index = np.minimum(np.searchsorted(edges, scores, side="right") - 1, int(bins) - 1)
    counts = np.bincount(index, minlength=int(bins))
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_confidence = np.bincount(index, weights=scores, minlength=int(bins)) / counts
        fraction_positive = np.bincount(index, weights=truth, minlength=int(bins)) / counts
    filled = counts > 0
    gap = np.abs(fraction_positive[filled] - mean_confidence[filled])
    ece = float(np.sum(counts[filled] * gap) / truth.size)
    return Reliability(edges, counts, mean_confidence, fraction_positive, ece)
