"""JointSVM: Maximum Margin Regression with paper 1's confidence estimate.

Implements ALGORITHMS.md sections 1.3-1.6 (our notation):

* Labels y in {-1, +1}^T are embedded as psi(y) = y / sqrt(T); the input kernel
  is the cosine-normalised polynomial kernel of L1-normalised histograms.
* The MMR dual  max sum(b) - 1/2 b' Q b,  0 <= b <= C,  Q = Kx * Ky  is solved
  with LIBSVM's one-class solver (scikit-learn's OneClassSVM on the precomputed
  Q): its alpha and offset rho give b = alpha / rho, with C = 1 / rho(nu). So
  nu in (0, 1] is the regularisation parameter that cross-validation tunes.
* raw(x) = sum_i b_i psi(y_i) k(x_i, x)  (P1 eq. 1); the inferred label vector
  is the training label vector with the highest joint score (eq. 2).
* Confidences (eqs. 3-6): an affine map gamma raw + mu is fitted by least
  squares (the paper's argmax is an argmin) to the inferred 0/1 vectors; the
  residual eta is turned into a probability by a logistic CDF; the output is
  s_t = p_t * u_t(y_inf), zero for affordances not inferred.

Each ambiguity of the paper is a constructor flag; the defaults are the
documented choices (closeness confidences, scalar calibration, in-sample).
"""
from __future__ import annotations

import numpy as np
from sklearn.base import BaseEstimator
from sklearn.model_selection import GroupKFold, KFold
from sklearn.svm import OneClassSVM
from sklearn.utils.validation import check_is_fitted, validate_data

from .kernels import normalized_polynomial_kernel

_CONFIDENCE_MODES = ("closeness", "one_sided", "literal")
_CALIBRATIONS = ("scalar", "per_affordance")
_CALIBRATION_SOURCES = ("in_sample", "out_of_fold")
_DECODINGS = ("candidates", "hypercube")
_BIASES = ("none", "median")


class JointSVM(BaseEstimator):
    """Multi-label JointSVM (MMR) with per-label confidences (paper 1, section 3.2).

    Parameters
    ----------
    degree, coef0 : float, default 3 and 1
        Polynomial input kernel (<x, x'> + coef0)^degree, cosine-normalised.
    nu : float in (0, 1], default 0.2
        LIBSVM one-class nu; the MMR box bound is C = 1 / rho(nu) (large nu, small C).
    output_kernel : callable or None
        K(Y1, Y2) on {-1, +1} label matrices returning a PSD (n1, n2) matrix; None
        is the linear kernel <psi(y), psi(y')>.
    decoding : "candidates" (paper: argmax over the training label vectors) or
        "hypercube" (componentwise sign of raw; linear output kernel only).
    bias : "none" (default) or "median" (post-hoc median bias added to raw).
    confidence_mode : "closeness" (default), "one_sided" or "literal" (ALGORITHMS.md 1.6).
    mu_logistic, sigma : float, default 0.5 and 0.1; location and scale of the logistic.
    calibration : "scalar" (paper: one gamma, mu) or "per_affordance".
    calibration_source : "in_sample" (paper) or "out_of_fold" (k-fold, by group when
        fit gets groups).
    n_calibration_folds : int, default 5
    tol : float, default 1e-3; LIBSVM stopping tolerance.
    cache_size : float, default 500 (MB); LIBSVM kernel cache.
    """

    def __init__(self, degree=3.0, coef0=1.0, nu=0.2, output_kernel=None, decoding="candidates",
                 bias="none", confidence_mode="closeness", mu_logistic=0.5, sigma=0.1,
                 calibration="scalar", calibration_source="in_sample", n_calibration_folds=5,
                 tol=1e-3, cache_size=500):
        self.degree = degree
        self.coef0 = coef0
        self.nu = nu
        self.output_kernel = output_kernel
        self.decoding = decoding
        self.bias = bias
        self.confidence_mode = confidence_mode
        self.mu_logistic = mu_logistic
        self.sigma = sigma
        self.calibration = calibration
        self.calibration_source = calibration_source
        self.n_calibration_folds = n_calibration_folds
        self.tol = tol
        self.cache_size = cache_size

    # ------------------------------------------------------------------ checks

    def _check_params(self):
        for name, value, options in (("decoding", self.decoding, _DECODINGS),
                                     ("bias", self.bias, _BIASES),
                                     ("confidence_mode", self.confidence_mode, _CONFIDENCE_MODES),
                                     ("calibration", self.calibration, _CALIBRATIONS),
                                     ("calibration_source", self.calibration_source,
                                      _CALIBRATION_SOURCES)):
            if value not in options:
                raise ValueError(f"{name} must be one of {options}, got {value!r}")
        if not 0 < self.nu <= 1:
            raise ValueError(f"nu must be in (0, 1], got {self.nu!r}")
        if not self.degree > 0:
            raise ValueError(f"degree must be > 0, got {self.degree!r}")
        if not self.sigma > 0:
            raise ValueError(f"sigma must be > 0, got {self.sigma!r}")
        if self.decoding == "hypercube" and self.output_kernel is not None:
            raise ValueError("decoding='hypercube' needs the linear output kernel")
        if int(self.n_calibration_folds) < 2:
            raise ValueError("n_calibration_folds must be >= 2")

    @staticmethod
    def _prepare_inputs(X: np.ndarray) -> np.ndarray:
        """L1-normalise each histogram (ALGORITHMS.md 1.7)."""
        if np.any(X < 0):
            raise ValueError("X must be non-negative histograms")
        sums = X.sum(axis=1, keepdims=True)
        if np.any(sums <= 0):
            raise ValueError("every row of X needs a positive sum (an empty histogram has no shape)")
        return X / sums

    def _kernel(self, A, B):
        return normalized_polynomial_kernel(A, B, degree=self.degree, coef0=self.coef0)

    def _output_gram(self, Y1: np.ndarray, Y2: np.ndarray) -> np.ndarray:
        """Output kernel on {-1, +1} label matrices."""
        if self.output_kernel is None:
            return (Y1 @ Y2.T) / Y1.shape[1]
        gram = np.asarray(self.output_kernel(Y1, Y2), dtype=np.float64)
        if gram.shape != (len(Y1), len(Y2)):
            raise ValueError(f"output_kernel returned shape {gram.shape}, expected "
                             f"{(len(Y1), len(Y2))}")
        return gram

    # ------------------------------------------------------------------ fit

    def fit(self, X, Y, groups=None):
        """Fit on descriptors X (n, d) and binary label matrix Y (n, T) in {0, 1}.

        groups : optional object ids, used by calibration_source="out_of_fold".
        """
        self._check_params()
        X, Y = validate_data(self, X, Y, multi_output=True, dtype=np.float64,
                             y_numeric=True, reset=True)
        if Y.ndim != 2:
            raise ValueError("Y must be a 2-D binary label matrix (n_samples, n_labels)")
        if not np.isin(Y, (0, 1)).all():
            raise ValueError("Y must hold only 0 and 1")
        if len(X) < 2:
            raise ValueError("JointSVM needs at least 2 training samples")
        self._fit_model(self._prepare_inputs(X), Y.astype(np.int8))
        self._fit_calibration(X, Y.astype(np.int8), groups)
        return self

    def _fit_model(self, X: np.ndarray, Y: np.ndarray) -> None:
        signs = 2.0 * Y - 1.0
        Q = self._kernel(X, X) * self._output_gram(signs, signs)
        solver = OneClassSVM(kernel="precomputed", nu=self.nu, tol=self.tol,
                             cache_size=self.cache_size).fit(Q)
        rho = float(solver.offset_[0])
        if not rho > 0:  # cannot happen for a PSD Q and nu > 0 (ALGORITHMS.md 1.4)
            raise RuntimeError(f"one-class solver returned rho = {rho}; Q is not PSD")
        support = solver.support_
        self.support_ = support
        self.dual_coef_ = solver.dual_coef_[0] / rho   # b = alpha / rho on the support
        self.C_ = 1.0 / rho
        self.support_inputs_ = X[support]
        self.support_signs_ = signs[support]
        self.candidates_ = np.unique(Y, axis=0)        # sorted distinct label vectors
        self.n_labels_ = Y.shape[1]
        self.bias_ = np.zeros(self.n_labels_)
        if self.bias == "median":
            psi = signs / np.sqrt(self.n_labels_)
            self.bias_ = np.median(psi - self._raw(X), axis=0)

    def _raw(self, X: np.ndarray) -> np.ndarray:
        """Raw predictions (P1 eq. 1), (n, T), on L1-normalised inputs."""
        weights = self.dual_coef_[:, None] * self.support_signs_ / np.sqrt(self.n_labels_)
        return self._kernel(X, self.support_inputs_) @ weights + self.bias_

    def _infer(self, X: np.ndarray, raw: np.ndarray) -> np.ndarray:
        """Inferred 0/1 label vectors (P1 eq. 2)."""
        if self.decoding == "hypercube":
            return (raw > 0).astype(np.int8)
        if self.output_kernel is None:
            scores = raw @ (2.0 * self.candidates_ - 1.0).T
        else:
            scores = (self._kernel(X, self.support_inputs_) * self.dual_coef_) @ \
                self._output_gram(self.support_signs_, 2.0 * self.candidates_ - 1.0)
        return self.candidates_[np.argmax(scores, axis=1)]  # ties: first candidate

    def _fit_calibration(self, X_raw: np.ndarray, Y: np.ndarray, groups) -> None:
        """gamma, mu of P1 eq. 3 (least squares) from in-sample or out-of-fold predictions."""
        X = self._prepare_inputs(X_raw)
        if self.calibration_source == "in_sample":
            raw = self._raw(X)
            inferred = self._infer(X, raw)
        else:
            raw, inferred = self._out_of_fold(X_raw, Y, groups)
        if self.calibration == "scalar":
            gamma, mu = _least_squares(raw.ravel(), inferred.ravel())
            self.gamma_ = np.full(self.n_labels_, gamma)
            self.mu_ = np.full(self.n_labels_, mu)
        else:
            fits = [_least_squares(raw[:, t], inferred[:, t]) for t in range(self.n_labels_)]
            self.gamma_ = np.array([g for g, _ in fits])
            self.mu_ = np.array([m for _, m in fits])

    def _out_of_fold(self, X_raw, Y, groups):
        folds = int(self.n_calibration_folds)
        if groups is not None:
            groups = np.asarray(groups)
            if len(groups) != len(X_raw):
                raise ValueError("groups must have one entry per sample")
            folds = min(folds, len(np.unique(groups)))
            if folds < 2:
                raise ValueError("out_of_fold calibration needs at least 2 groups")
            splits = GroupKFold(n_splits=folds).split(X_raw, Y, groups)
        else:
            splits = KFold(n_splits=min(folds, len(X_raw)), shuffle=False).split(X_raw)
        raw = np.zeros(Y.shape)
        inferred = np.zeros(Y.shape, dtype=np.int8)
        params = {**self.get_params(), "calibration_source": "in_sample"}
        for train, test in splits:
            model = JointSVM(**params)
            model._fit_model(self._prepare_inputs(X_raw[train]), Y[train])
            X_test = self._prepare_inputs(X_raw[test])
            raw[test] = model._raw(X_test)
            inferred[test] = model._infer(X_test, raw[test])
        return raw, inferred

    # ------------------------------------------------------------------ predict

    def _validated(self, X) -> np.ndarray:
        check_is_fitted(self, "dual_coef_")
        X = validate_data(self, X, dtype=np.float64, reset=False)
        return self._prepare_inputs(X)

    def decision_function(self, X) -> np.ndarray:
        """Raw predictions raw(x) (P1 eq. 1), shape (n, T)."""
        return self._raw(self._validated(X))

    def predict_inferred(self, X) -> np.ndarray:
        """Inferred label vectors y_inf(x) in {0, 1} (P1 eq. 2), shape (n, T)."""
        X = self._validated(X)
        return self._infer(X, self._raw(X))

    def predict_confidence(self, X) -> np.ndarray:
        """Per-affordance scores s_t = p_t * u_t(y_inf) in [0, 1] (P1 eq. 6), shape (n, T)."""
        X = self._validated(X)
        raw = self._raw(X)
        inferred = self._infer(X, raw)
        eta = inferred - self.gamma_ * raw - self.mu_
        z = {"closeness": np.abs(eta), "one_sided": eta, "literal": -eta}[self.confidence_mode]
        p = 1.0 / (1.0 + np.exp(np.clip((z - self.mu_logistic) / self.sigma, -700, 700)))
        return p * inferred

    def predict(self, X, threshold: float = 0.5) -> np.ndarray:
        """Affordances whose score reaches `threshold`, as a 0/1 matrix (n, T)."""
        if not 0 <= threshold <= 1:
            raise ValueError(f"threshold must be in [0, 1], got {threshold!r}")
        scores = self.predict_confidence(X)
        return ((scores >= threshold) & (scores > 0)).astype(np.int8)

    def score(self, X, Y) -> float:
        """Mean similarity S (P1 eq. 7, false-discovery reading) of the confidences against Y."""
        from ..evaluate.similarity import similarity

        return float(similarity(Y, self.predict_confidence(X)).mean())

    def __sklearn_tags__(self):
        tags = super().__sklearn_tags__()
        tags.target_tags.multi_output = True
        tags.target_tags.required = True
        return tags


def _least_squares(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(gamma, mu) minimising ||y - gamma x - mu||^2 (P1 eq. 3 with argmin)."""
    variance = np.var(x)
    if variance <= 0:
        return 0.0, float(np.mean(y))
    gamma = float(np.mean((x - x.mean()) * (y - y.mean())) / variance)
    return gamma, float(y.mean() - gamma * x.mean())
