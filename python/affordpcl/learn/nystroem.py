"""Landmark (Nystroem) form of the normalised polynomial kernel, for the JointSVM's
approximate solver (docs/algorithms.md section 8.11).

Nystroem approximates k(x, x') by k_L(x)ᵀ K_LL⁺ k_L(x'), with k_L(x) the kernel of x
against m landmarks (training rows drawn uniformly, seeded) and K_LL their Gram. Its
features are φ(x) = P k_L(x) with P = Λ^(-1/2) Uᵀ from the eigendecomposition of K_LL
(eigenvalues below a relative floor dropped: landmarks that duplicate each other add no
dimension). The solver never forms φ for the training rows: it keeps k_L of every row
(n x m, float32: the one large array) and applies P to its m x r parameters instead, which
costs m^2 r per iteration where forming φ would cost n m^2 once and a second n x m array.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernels import kernel_blocks, normalized_polynomial_kernel

#: Eigenvalues of K_LL below this fraction of the largest are dropped (their directions
#: are numerically landmark duplicates and would amplify rounding by 1/sqrt(lambda)).
EIGENVALUE_FLOOR = 1e-10


@dataclass(frozen=True)
class LandmarkKernel:
    """The kernel of training rows against landmarks, and the map to Nystroem features.

    landmarks : (m, d) L1-normalised landmark inputs.
    rows : (n, m) float32, k(x_i, l_j) of each training row.
    projection : (k, m), P with φ(x) = P k_L(x) (k <= m: the rank kept).
    """

    landmarks: np.ndarray
    rows: np.ndarray
    projection: np.ndarray

    def take(self, index) -> LandmarkKernel:
        """The same landmarks and map for a subset of the rows (a held-out fold's training
        part): the landmarks are a feature map chosen without labels, so the folds share it."""
        return LandmarkKernel(self.landmarks, self.rows[index], self.projection)


#: Rows per block when the float32 landmark kernel meets float64 weights (each block is
#: converted on its own: converting all of it would double the largest array).
_BLOCK_ROWS = 4096


def row_blocks(n_rows: int):
    """Row slices of the blocks the landmark kernel is processed in."""
    for start in range(0, n_rows, _BLOCK_ROWS):
        yield slice(start, min(start + _BLOCK_ROWS, n_rows))


def transposed_product(rows: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """rows.T @ weights in float64, (m, c), for float32 rows (n, m) and weights (n, c)."""
    total = np.zeros((rows.shape[1], weights.shape[1]))
    for block in row_blocks(len(rows)):
        total += rows[block].T.astype(np.float64) @ weights[block]
    return total


def landmark_kernel(
    X: np.ndarray, n_components: int, *, degree: float, coef0: float, seed
) -> LandmarkKernel:
    """Nystroem landmarks drawn from the rows of X (all of them when n_components >= n)."""
    rng = np.random.default_rng(seed)
    if n_components >= len(X):
        index = np.arange(len(X))
    else:
        index = np.sort(rng.choice(len(X), size=n_components, replace=False))
    landmarks = np.ascontiguousarray(X[index])
    gram = normalized_polynomial_kernel(landmarks, landmarks, degree=degree, coef0=coef0)
    values, vectors = np.linalg.eigh((gram + gram.T) / 2)
    keep = values > EIGENVALUE_FLOOR * values.max()
    projection = (vectors[:, keep] / np.sqrt(values[keep])).T
    rows = np.empty((len(X), len(landmarks)), dtype=np.float32)
    for block_rows, block in kernel_blocks(X, landmarks, degree=degree, coef0=coef0):
        rows[block_rows] = block
    return LandmarkKernel(landmarks, rows, np.ascontiguousarray(projection))
