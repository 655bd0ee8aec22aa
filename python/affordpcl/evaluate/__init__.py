"""Evaluation: segmentation against ground truth; paper 1's similarity S, ROC curves, protocol."""
from .protocol import balanced_draw
from .roc import AveragedRoc, RocCurve, average_roc, roc_curve
from .segmentation import ObjectMatch, match_objects, segmentation_ari
from .similarity import affordance_similarity, object_similarity, similarity

__all__ = ["AveragedRoc", "ObjectMatch", "RocCurve", "affordance_similarity", "average_roc",
           "balanced_draw", "match_objects", "object_similarity", "roc_curve",
           "segmentation_ari", "similarity"]
