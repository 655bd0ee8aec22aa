"""Evaluation: segmentation against ground truth; paper 1's similarity S, ROC curves, protocols,
tables and figures. Names load on first use (`affordpcl._lazy`)."""

from .._lazy import lazy_exports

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
    "affordance_similarity": "similarity",
    "object_similarity": "similarity",
    "similarity": "similarity",
}
__all__ = sorted(_EXPORTS)
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
