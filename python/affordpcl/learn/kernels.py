"""Input kernels for the JointSVM (docs/algorithms.md sections 8.4 and 8.5).

Two forms of one kernel, the cosine-normalised polynomial kernel of
L1-normalised histograms:

* `normalized_polynomial_kernel(A, B)`: the whole (len(A), len(B)) matrix at
  once. Simple; the reference the blocked forms are tested against.
* `joint_gram(X, codes, output_gram)`: the MMR matrix Q = Kx * Ky of a training
  set, written block by block into one preallocated float64 array. At 20,000
  views Q alone is 3.2 GB; forming Kx, Ky and their product as whole matrices
  (plus numpy's temporaries for the power and the normalisation) needed about
  five times that. Each block's temporaries are a few MB. Ky is looked up from
  the (n_candidates, n_candidates) output Gram of the distinct label vectors
  (training sets have tens of them, not thousands), so a user output kernel is
  evaluated on candidates only.
* `kernel_blocks(A, B)`: the rows of normalized_polynomial_kernel(A, B) in
  blocks, for predictions against the support vectors without an n x n_sv
  matrix and its temporaries.

The cost of Q is a handful of passes over n^2 float64 values, so the blocked
code counts passes: integer degrees are raised by repeated squaring (numpy's
general float power is far slower than a multiply and was the largest cost of
fitting: docs/decisions.md, "Q built in place, block by block, in plain pages,
with no copy into LIBSVM"); with coef0 >= 0 and
non-negative inputs (histograms) <x, x'> + c >= 0, so no sign is needed, and c
is absorbed into the matrix product as an extra input column sqrt(c); the
normalisation and Ky of row i are one row of a small (n_candidates, n) table,
scaled. Six passes per block instead of ten.
"""

from __future__ import annotations

import mmap
from numbers import Real

import numpy as np

#: Elements per block (16 MB of float64): small enough for the caches and for
#: memory, large enough for BLAS to run at speed.
_BLOCK_ELEMENTS = 1 << 21


def _signed_power_inplace(
    values: np.ndarray, degree: float, work=None, *, nonnegative: bool = False
) -> np.ndarray:
    """values <- sign(v) |v|^d in place (fractional d stays real, as in the reference code).

    work : optional pair of scratch arrays of values' shape, reused across blocks
        (fresh large temporaries cost page faults that took longer than the arithmetic).
    nonnegative : the caller knows v >= 0, so sign(v) |v|^d = v^d.

    Integer d: sign(v) |v|^d = v |v|^(d-1), with |v|^(d-1) by repeated squaring
    (about 2 log2(d) multiplies; d = 3 costs three passes in all).
    """
    if degree == 1:
        return values
    magnitude, factor = work if work is not None else (np.empty_like(values), np.empty_like(values))
    if float(degree).is_integer():
        if nonnegative:
            np.copyto(magnitude, values)
        else:
            np.abs(values, out=magnitude)
        values *= _integer_power(magnitude, int(degree) - 1, factor)
    else:
        np.abs(values, out=magnitude)
        np.sign(values, out=values)
        magnitude **= degree
        values *= magnitude
    return values


def _integer_power(base: np.ndarray, exponent: int, spare: np.ndarray) -> np.ndarray:
    """base ** exponent (exponent >= 1) by binary exponentiation; overwrites base, and
    returns either base or spare."""
    result = None
    while True:
        if exponent & 1:
            if result is None and exponent == 1:  # the highest bit: base is final, no copy
                result = base
            elif result is None:
                np.copyto(spare, base)
                result = spare
            else:
                result *= base
        exponent >>= 1
        if not exponent:
            return result
        base *= base


def _check_degree(degree) -> None:
    """A degree must be a finite positive number (d <= 0 is no polynomial kernel, and
    the repeated squaring below would never end on a negative exponent)."""
    if isinstance(degree, bool) or not isinstance(degree, Real) or not 0 < degree < np.inf:
        raise ValueError(f"the kernel degree must be a finite number > 0, got {degree!r}")


def _self_similarity(A: np.ndarray, degree: float, coef0: float) -> np.ndarray:
    """k(a, a) for each row; every one must be positive to normalise."""
    _check_degree(degree)
    diagonal = _signed_power_inplace(np.einsum("ij,ij->i", A, A) + coef0, degree)
    if not np.all(diagonal > 0):
        raise ValueError(
            "the polynomial kernel is not positive on some inputs "
            "(raise coef0 so that <x, x> + coef0 > 0)"
        )
    return diagonal


def _block_rows(n_columns: int) -> int:
    return max(1, _BLOCK_ELEMENTS // max(1, n_columns))


def normalized_polynomial_kernel(
    A: np.ndarray, B: np.ndarray, *, degree: float = 3.0, coef0: float = 1.0
) -> np.ndarray:
    """Cosine-normalised polynomial kernel k(a, b) / sqrt(k(a, a) k(b, b)).

    k(a, b) = sign(<a, b> + c) |<a, b> + c|^d. The normalisation puts every
    feature vector on the unit sphere of the feature space, which is the MMR
    dual's margin scaling made explicit (each example's margin and box become 1).
    """
    _check_degree(degree)
    A = np.asarray(A, dtype=np.float64)
    B = np.asarray(B, dtype=np.float64)
    cross = _signed_power_inplace(A @ B.T + coef0, degree)
    cross /= np.sqrt(
        np.outer(_self_similarity(A, degree, coef0), _self_similarity(B, degree, coef0))
    )
    return cross


class _BlockedKernel:
    """Row blocks of the normalised kernel of A against B, each computed in place."""

    def __init__(self, A, B, degree: float, coef0: float):
        same = B is A
        A = np.ascontiguousarray(A, dtype=np.float64)
        B = A if same else np.ascontiguousarray(B, dtype=np.float64)
        self.degree = degree
        self.scale_a = 1.0 / np.sqrt(_self_similarity(A, degree, coef0))
        self.scale_b = 1.0 / np.sqrt(_self_similarity(B, degree, coef0))
        # <a, b> + c >= 0 for non-negative inputs and c >= 0: c becomes an input column.
        self.nonnegative = coef0 >= 0 and A.min(initial=0) >= 0 and B.min(initial=0) >= 0
        if self.nonnegative:
            self.A, self.shift = _with_constant(A, coef0), 0.0
            self.B = self.A if B is A else _with_constant(B, coef0)
        else:
            self.A, self.B, self.shift = A, B, coef0
        self.step = _block_rows(len(B))
        self.work = (np.empty((self.step, len(B))), np.empty((self.step, len(B))))

    def rows(self):
        for start in range(0, len(self.A), self.step):
            yield slice(start, min(start + self.step, len(self.A)))

    def scratch(self, rows: slice) -> tuple[np.ndarray, np.ndarray]:
        size = rows.stop - rows.start
        return self.work[0][:size], self.work[1][:size]

    def fill(self, out: np.ndarray, rows: slice, *, scale_columns: bool = True) -> np.ndarray:
        """out <- kernel block of rows (without the column normalisation if not asked)."""
        np.matmul(self.A[rows], self.B.T, out=out)
        if self.shift:
            out += self.shift
        _signed_power_inplace(out, self.degree, self.scratch(rows), nonnegative=self.nonnegative)
        out *= self.scale_a[rows, None]
        if scale_columns:
            out *= self.scale_b
        return out


#: The median kernel value between a view and its 10th nearest training neighbour that
#: degree="auto" aims at (docs/algorithms.md section 8.8).
AUTO_NEIGHBOUR_KERNEL = 0.2
_AUTO_NEIGHBOUR = 10
_AUTO_SAMPLE = 1000
_AUTO_DEGREE_RANGE = (1.0, 40.0)


def auto_degree(X: np.ndarray, *, coef0: float = 0.0, groups=None) -> float:
    """The degree d at which the median over views of k(x, its 10th nearest neighbour)
    is AUTO_NEIGHBOUR_KERNEL, with k = kappa^d and kappa the normalised kernel of degree 1;
    clipped to [1, 40]. Views are the first 1,000 rows of X against all rows (enough for a
    median, and no random step), so the degree is deterministic.

    groups : optional object id of each row; neighbours are then views of other objects
        only. The scale that matters is the one between objects (a model must generalise to
        new ones), and views of one object are close: on the built-in corpus at 10 views
        per object the 10th neighbour among all views gave d = 30, among other objects' 15.
    """
    X = np.asarray(X, dtype=np.float64)
    groups = np.arange(len(X)) if groups is None else np.asarray(groups)
    rows = X[:_AUTO_SAMPLE]
    neighbours = np.full(len(rows), np.nan)
    for block_rows, kappa in kernel_blocks(rows, X, degree=1, coef0=coef0):
        same = groups[block_rows, None] == groups[None, :]
        kappa[same] = -np.inf  # itself, and views of the same object
        k = int(min(_AUTO_NEIGHBOUR, (~same).sum(axis=1).min()))
        if k > 0:
            neighbours[block_rows] = np.partition(kappa, -k, axis=1)[:, -k]
    if not np.isfinite(neighbours).any():
        return _AUTO_DEGREE_RANGE[0]
    neighbour = np.nanmedian(neighbours)
    low, high = _AUTO_DEGREE_RANGE
    if neighbour >= 1.0:
        return high
    if neighbour <= AUTO_NEIGHBOUR_KERNEL:
        return low
    return float(np.clip(np.log(AUTO_NEIGHBOUR_KERNEL) / np.log(neighbour), low, high))


def _fresh_matrix(n: int) -> np.ndarray:
    """An uninitialised C-contiguous float64 (n, n) array in its own anonymous mapping.

    numpy asks for transparent huge pages on large arrays (madvise); on this
    machine's kernel the page faults then compact memory, and first touching a
    large Q took several times longer than with plain pages (benchmarks/README.md,
    "Learning", "Plain pages for Q"). The mapping is released
    with the array (its base).
    """
    buffer = mmap.mmap(-1, max(1, 8 * n * n))
    return np.frombuffer(buffer, dtype=np.float64, count=n * n).reshape(n, n)


def _with_constant(A: np.ndarray, coef0: float) -> np.ndarray:
    return np.hstack([A, np.full((len(A), 1), np.sqrt(coef0))])


def kernel_blocks(A: np.ndarray, B: np.ndarray, *, degree: float = 3.0, coef0: float = 1.0):
    """Yield (row slice, block) with block = normalized_polynomial_kernel(A[rows], B)."""
    kernel = _BlockedKernel(A, B, degree, coef0)
    for rows in kernel.rows():
        yield rows, kernel.fill(np.empty((rows.stop - rows.start, len(kernel.B))), rows)


def joint_gram(
    X: np.ndarray,
    codes: np.ndarray,
    output_gram: np.ndarray,
    *,
    degree: float = 3.0,
    coef0: float = 1.0,
) -> np.ndarray:
    """Q = Kx * Ky (docs/algorithms.md sections 8.3-8.4) as one C-contiguous float64 (n, n) array.

    X : (n, d) float64 inputs (already L1-normalised).
    codes : (n,) int, the index of each sample's label vector among the candidates.
    output_gram : (n_candidates, n_candidates) output kernel of the candidates, so
        that Ky[i, j] = output_gram[codes[i], codes[j]].

    Each block of rows is computed in place in Q (no temporary the size of Q).
    """
    codes = np.asarray(codes, dtype=np.intp)
    kernel = _BlockedKernel(X, X, degree, coef0)
    # Row i of Ky, normalised by the columns' 1/sqrt k(x_j, x_j): row codes[i] of this table.
    table = np.asarray(output_gram, dtype=np.float64)[:, codes] * kernel.scale_b
    Q = _fresh_matrix(len(X))
    for rows in kernel.rows():
        block = kernel.fill(Q[rows], rows, scale_columns=False)
        block *= np.take(table, codes[rows], axis=0, out=kernel.scratch(rows)[0])
    return Q
