"""Learners above the geometry: paper 1's JointSVM (multi-label, with confidences)."""
from .joint_svm import JointSVM
from .kernels import normalized_polynomial_kernel

__all__ = ["JointSVM", "normalized_polynomial_kernel"]
