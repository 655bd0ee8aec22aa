"""Evaluation: segmentation against ground truth; paper 1's similarity S, ROC curves, protocols,
tables and figures."""

from .protocols import compare_training_sets, leave_one_object_out, train_test
from .results import EvaluationResult
from .roc import AveragedRoc, RocCurve, average_roc, rank_auc, roc_curve
from .segmentation import (
    ObjectMatch,
    SegmentationScore,
    match_objects,
    score_segmentation,
    segmentation_ari,
)
from .segmentation_frames import SegmentationEvaluation, evaluate_segmentation
from .similarity import affordance_similarity, object_similarity, similarity

__all__ = [
    "AveragedRoc",
    "EvaluationResult",
    "ObjectMatch",
    "RocCurve",
    "SegmentationEvaluation",
    "SegmentationScore",
    "affordance_similarity",
    "average_roc",
    "compare_training_sets",
    "evaluate_segmentation",
    "leave_one_object_out",
    "match_objects",
    "object_similarity",
    "rank_auc",
    "roc_curve",
    "score_segmentation",
    "segmentation_ari",
    "similarity",
    "train_test",
]
