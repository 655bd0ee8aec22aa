"""The scaled JointSVM path (blocked Q, predictions against support vectors only) gives
the reference path's solution, satisfies the MMR KKT conditions, and keeps its memory
to about one copy of Q."""

import tracemalloc

import numpy as np
import pytest
from sklearn.svm import OneClassSVM

from affordpcl.learn import JointSVM, kernels, normalized_polynomial_kernel

T = 11


def _views(n, seed=0, n_families=6, objects_per_family=5, dims=144):
    """Histograms of objects grouped in families; a family shares a prototype and labels."""
    rng = np.random.default_rng(seed)
    labels = (rng.random((n_families, T)) < 0.4).astype(np.uint8)
    prototypes = rng.dirichlet(np.full(dims, 0.3), size=n_families)
    objects = rng.integers(0, n_families * objects_per_family, size=n)
    family = objects // objects_per_family
    shapes = rng.gamma(prototypes[family] * dims * 3 + 0.05)  # Dirichlet rows, unnormalised
    return shapes, labels[family], objects


@pytest.fixture
def small_blocks(monkeypatch):
    """Blocks of 1000 elements, so that even small matrices span many (ragged) blocks."""
    monkeypatch.setattr(kernels, "_BLOCK_ELEMENTS", 1000)


def _reference_q(X, Y, degree, coef0, output=None, *, centred=True):
    """Q written out; centred (the default embedding): the output kernel centred over the
    samples (H K H) plus the constant coordinate's lambda^2 (docs/algorithms.md 8.6)."""
    Xn = X / X.sum(axis=1, keepdims=True)
    S = 2.0 * Y - 1
    K = S @ S.T / Y.shape[1] if output is None else output(S, S)
    H = np.eye(len(Y)) - 1.0 / len(Y)
    Ky = H @ K @ H + 1e-3 if centred else K
    return normalized_polynomial_kernel(Xn, Xn, degree=degree, coef0=coef0) * Ky


# Negative coef0 makes <x, x'> + c < 0 for some pairs: the general signed-power path.
@pytest.mark.parametrize(
    "degree, coef0",
    [
        (3, 0.0),
        (3, 1.0),
        (2, 0.0),
        (1, 0.5),
        (2.5, 1.0),
        (12, 1.0),
        (40, 0.0),
        (3, -0.005),
        (2, -0.005),
    ],
)
def test_blocked_q_equals_the_reference(small_blocks, degree, coef0):
    X, Y, _ = _views(97)
    Xn = X / X.sum(axis=1, keepdims=True)
    candidates, codes = np.unique(Y, axis=0, return_inverse=True)
    S = 2.0 * candidates - 1
    Q = kernels.joint_gram(Xn, codes.ravel(), S @ S.T / T, degree=degree, coef0=coef0)
    if coef0 < 0:
        assert (Xn @ Xn.T + coef0).min() < 0
    assert Q.dtype == np.float64 and Q.flags.c_contiguous  # what OneClassSVM takes uncopied
    reference = _reference_q(X, Y, degree, coef0, centred=False)
    np.testing.assert_allclose(Q, reference, rtol=1e-12, atol=1e-14)


def test_signed_power_of_negative_values():
    values = np.array([[-2.0, -0.5, 0.0, 0.5, 2.0]])
    for degree in (2, 3, 2.5, 7, 8, 40):
        expected = np.sign(values) * np.abs(values) ** degree
        np.testing.assert_allclose(kernels._signed_power_inplace(values.copy(), degree), expected)


def test_kernel_blocks_cover_the_whole_kernel(small_blocks):
    rng = np.random.default_rng(1)
    A, B = rng.random((53, 8)), rng.random((29, 8))
    full = np.empty((53, 29))
    for rows, block in kernels.kernel_blocks(A, B, degree=3, coef0=1):
        full[rows] = block
    np.testing.assert_allclose(full, normalized_polynomial_kernel(A, B), rtol=1e-13)


@pytest.mark.parametrize("output_kernel", [None, lambda A, B: (A @ B.T / A.shape[1] + 1) ** 2 / 4])
def test_scaled_fit_matches_the_one_class_reference(small_blocks, output_kernel):
    X, Y, _ = _views(300, seed=2)
    model = JointSVM(nu=0.3, tol=1e-8, output_kernel=output_kernel).fit(X, Y)
    solver = OneClassSVM(kernel="precomputed", nu=0.3, tol=1e-8).fit(
        _reference_q(X, Y, model.degree_, model.coef0, output_kernel)
    )
    beta = np.zeros(len(X))
    beta[solver.support_] = solver.dual_coef_[0] / solver.offset_[0]
    ours = np.zeros(len(X))
    ours[model.support_] = model.dual_coef_
    np.testing.assert_allclose(ours, beta, atol=1e-5 * beta.max())  # within solver tolerance
    # Predictions: the reference raw(x) = sum_i b_i psi(y_i) k(x_i, x) over all samples.
    Xn = X / X.sum(axis=1, keepdims=True)
    signs = 2.0 * Y - 1
    raw = normalized_polynomial_kernel(Xn, Xn, degree=model.degree_, coef0=model.coef0) @ (
        beta[:, None] * (signs - signs.mean(axis=0)) / np.sqrt(T)
    )
    np.testing.assert_allclose(model.decision_function(X), raw, atol=1e-5 * np.abs(raw).max())


def test_kkt_conditions_of_the_mmr_dual():
    X, Y, _ = _views(800, seed=3)
    model = JointSVM(nu=0.2, tol=1e-6).fit(X, Y)
    Q = _reference_q(X, Y, model.degree_, model.coef0)
    beta = np.zeros(len(X))
    beta[model.support_] = model.dual_coef_
    C, eps = model.C_, 1e-6 * model.C_
    gradient = Q @ beta - 1  # of min 1/2 b'Qb - 1'b
    lower, upper = beta <= eps, beta >= C - eps
    free = ~lower & ~upper
    assert free.sum() > 10 and lower.sum() > 10
    assert np.all(beta >= 0) and np.all(beta <= C * (1 + 1e-9))
    assert np.abs(gradient[free]).max() < 1e-4
    assert gradient[lower].min() > -1e-4
    if upper.any():
        assert gradient[upper].max() < 1e-4


def test_fit_memory_is_about_one_q(monkeypatch):
    monkeypatch.setattr(kernels, "_BLOCK_ELEMENTS", 1 << 15)  # blocks of 0.25 MB
    n = 1500
    X, Y, _ = _views(n, seed=4)
    q_bytes = 8 * n * n
    tracemalloc.start()
    JointSVM().fit(X, Y)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    # The unblocked path held Kx, Ky, their product and the power's temporaries: ~5 Q.
    # Q itself lives in an anonymous mapping, which tracemalloc does not see; what is
    # traced (copies of X, 0.25 MB blocks, predictions) must stay well below one Q.
    assert peak < 0.5 * q_bytes, f"peak {peak / 2**20:.0f} MB for Q of {q_bytes / 2**20:.0f} MB"


def test_constant_label_columns_are_valid():
    X, Y, _ = _views(120, seed=5)
    Y = Y.copy()
    Y[:, 0], Y[:, 1] = 0, 1
    scores = JointSVM().fit(X, Y).predict_confidence(X)
    assert np.all(scores[:, 0] == 0)
    assert np.all(scores[:, 1] > 0)
