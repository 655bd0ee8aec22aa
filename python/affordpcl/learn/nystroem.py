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
from threadpoolctl import threadpool_limits

from .kernels import kernel_blocks, normalized_polynomial_kernel

#: Eigenvalues of K_LL below this fraction of the largest are dropped (their directions
#: are numerically landmark duplicates and would amplify rounding by 1/sqrt(lambda)).
EIGENVALUE_FLOOR = 1e-10


#: Rows per block of every pass over the landmark kernel (about 8 MB of float32 at 1,000
#: landmarks: in cache while margins and gradient are computed from it; float64 weights
#: meet one converted block at a time, never a float64 copy of the whole).
BLOCK_ROWS = 2048


@dataclass(frozen=True)
class LandmarkKernel:
    """The kernel of training rows against landmarks, and the map to Nystroem features.

    landmarks : (m, d) L1-normalised landmark inputs.
    rows : (N, m) float32, k(x_i, l_j) of each training row.
    projection : (k, m), P with phi(x) = P k_L(x) (k <= m: the rank kept).
    index : the rows of `rows` this kernel stands for (None: all), so that a held-out fold
        is a view of the whole fit's kernel, not a copy (1.3 GB at 200,000 views, m = 2,000).
    """

    landmarks: np.ndarray
    rows: np.ndarray
    projection: np.ndarray
    index: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.rows) if self.index is None else len(self.index)

    def take(self, index) -> LandmarkKernel:
        """The same landmarks and map for a subset of the rows (a held-out fold's part): the
        landmarks are a feature map chosen without labels, so the folds share it."""
        index = np.asarray(index)
        whole = index if self.index is None else self.index[index]
        return LandmarkKernel(self.landmarks, self.rows, self.projection, whole)

    def blocks(self):
        """(slice of this kernel's rows, their (b, m) float32 kernel) in blocks."""
        for start in range(0, len(self), BLOCK_ROWS):
            rows = slice(start, min(start + BLOCK_ROWS, len(self)))
            yield rows, self.rows[rows] if self.index is None else self.rows[self.index[rows]]

    def gather(self, which=None) -> np.ndarray:
        """The (len, m) kernel of the rows `which` (a mask or indices; None: all) as an array
        (no copy for all rows of an unindexed kernel)."""
        if which is None:
            return self.rows if self.index is None else self.rows[self.index]
        return self.rows[which] if self.index is None else self.rows[self.index[which]]

    def transposed_product(self, weights: np.ndarray) -> np.ndarray:
        """kernel.T @ weights in float64, (m, c), for weights (len, c)."""
        total = np.zeros((self.rows.shape[1], weights.shape[1]))
        for rows, block in self.blocks():
            total += block.T.astype(np.float64) @ weights[rows]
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
    # One BLAS thread: on this shared 2-core machine the eigendecomposition of a 2,000 x 2,000
    # Gram took 1.6 s on one thread against 8.1 s on two, and the 20,000 x 2,000 kernel 1.2 s
    # against 1.6 s (section 8.11).
    with threadpool_limits(1, "blas"):
        gram = normalized_polynomial_kernel(landmarks, landmarks, degree=degree, coef0=coef0)
        values, vectors = np.linalg.eigh((gram + gram.T) / 2)
        keep = values > EIGENVALUE_FLOOR * values.max()
        projection = (vectors[:, keep] / np.sqrt(values[keep])).T
        rows = np.empty((len(X), len(landmarks)), dtype=np.float32)
        for block_rows, block in kernel_blocks(X, landmarks, degree=degree, coef0=coef0):
            rows[block_rows] = block
    return LandmarkKernel(landmarks, rows, np.ascontiguousarray(projection))
