"""Evaluation: segmentation against ground truth, and paper 1's similarity measure S."""
from .segmentation import ObjectMatch, match_objects, segmentation_ari
from .similarity import affordance_similarity, object_similarity, similarity

__all__ = ["ObjectMatch", "affordance_similarity", "match_objects", "object_similarity",
           "segmentation_ari", "similarity"]
