"""Input kernels for the JointSVM (docs: ALGORITHMS.md 1.3 and 1.7)."""
from __future__ import annotations

import numpy as np


def _signed_power(values: np.ndarray, degree: float) -> np.ndarray:
    # sign(v) |v|^d, so that fractional degrees stay real (as in the reference code).
    return np.sign(values) * np.abs(values) ** degree


def normalized_polynomial_kernel(A: np.ndarray, B: np.ndarray, *, degree: float = 3.0,
                                 coef0: float = 1.0) -> np.ndarray:
    """Cosine-normalised polynomial kernel k(a, b) / sqrt(k(a, a) k(b, b)).

    k(a, b) = sign(<a, b> + c) |<a, b> + c|^d. The normalisation puts every
    feature vector on the unit sphere of the feature space, which is the MMR
    dual's margin scaling made explicit (each example's margin and box become 1).
    """
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    cross = _signed_power(A @ B.T + coef0, degree)
    diag_a = _signed_power(np.einsum("ij,ij->i", A, A) + coef0, degree)
    diag_b = _signed_power(np.einsum("ij,ij->i", B, B) + coef0, degree)
    scale = np.sqrt(np.outer(diag_a, diag_b))
    if not np.all(scale > 0):
        raise ValueError("the polynomial kernel is not positive on some inputs "
                         "(raise coef0 so that <x, x> + coef0 > 0)")
    return cross / scale
