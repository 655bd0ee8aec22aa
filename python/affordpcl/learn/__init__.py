"""Learners above the geometry: paper 1's JointSVM (multi-label, with confidences)."""
from .joint_svm import JointSVM
from .kernels import normalized_polynomial_kernel
from .persistence import load_model, save_model
from .selection import DEFAULT_GRID, select_model

__all__ = ["DEFAULT_GRID", "JointSVM", "load_model", "normalized_polynomial_kernel", "save_model",
           "select_model"]
