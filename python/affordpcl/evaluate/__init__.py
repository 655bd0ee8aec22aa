"""Evaluation: segmentation against ground truth; paper 1's similarity S, ROC curves, protocols,
tables and figures. Names load on first use (`affordpcl._lazy`)."""

from .._lazy import lazy_exports

# Eager: `similarity` names both a submodule and its function, and importing the submodule
# sets the package attribute to the module; binding the function here keeps it the function.
# (The module is pure numpy.)
from .similarity import affordance_similarity, object_similarity, similarity

_EXPORTS = {
    "compare_training_sets": "protocols",
    "leave_one_object_out": "protocols",
    "train_test": "protocols",
    "EvaluationResult": "results",
    "AveragedRoc": "roc",
    "RocCurve": "roc",
    "average_roc": "roc",
    "rank_auc": "roc",
    "roc_curve": "roc",
    "ObjectMatch": "segmentation",
    "SegmentationScore": "segmentation",
    "match_objects": "segmentation",
    "score_segmentation": "segmentation",
    "segmentation_ari": "segmentation",
    "SegmentationEvaluation": "segmentation_frames",
    "evaluate_segmentation": "segmentation_frames",
}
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
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
