"""Evaluation: segmentation against ground truth (and, later, paper 1's similarity and ROC)."""
from .segmentation import ObjectMatch, match_objects, segmentation_ari

__all__ = ["ObjectMatch", "match_objects", "segmentation_ari"]
