"""JointSVM: Maximum Margin Regression with paper 1's confidence estimate.

Implements docs/algorithms.md sections 8-9 (our notation):

* Labels y in {0, 1}^T become signs s = 2y - 1, embedded as psi(y) = (s - m) / sqrt(T).
  m is the mean sign vector of the training set ("centred", the default) or 0 (the paper's
  embedding, "paper"). The MMR has no offset: every prediction is a combination of training
  embeddings, so with m = 0 a label that most training views lack is pulled towards "absent"
  everywhere and rare labels are never inferred. Centring is the offset the output space
  needs (section 8.6 derives it): the model predicts the deviation from the mean label vector.
* The input kernel is the cosine-normalised polynomial kernel of L1-normalised histograms.
* The MMR dual  max sum(b) - 1/2 b' Q b,  0 <= b <= C,  Q = Kx * Ky  is solved
  with LIBSVM's one-class solver (scikit-learn's OneClassSVM on the precomputed
  Q): its alpha and offset rho give b = alpha / rho, with C = 1 / rho(nu). So
  nu in (0, 1) is the regularisation parameter that cross-validation tunes.
* raw(x) = sum_i b_i psi(y_i) k(x_i, x)  (P1 eq. 1) predicts psi(y); the inferred label
  vector is the training label vector of largest joint score (eq. 2), or optionally the one
  whose embedding is nearest to raw (the same for the paper's unit-norm embedding).
* Confidences (eqs. 3-6): an affine map gamma raw + mu is fitted by least
  squares (the paper's argmax is an argmin) to the inferred 0/1 vectors; the
  residual eta is turned into a probability by a logistic CDF; the output is
  s_t = p_t * u_t(y_inf), zero for affordances not inferred.
* threshold_: the confidence threshold of `predict`, chosen on the ROC of out-of-fold
  confidences (paper 1 reads 0.03 off Fig. 3e), or given.

Scale (times and memory at up to 20,000 views: benchmarks/README.md,
"Learning"): Q is built block by block in one float64
C-contiguous array (kernels.joint_gram), which is what OneClassSVM takes
without a copy; Ky comes from the few distinct label vectors; Q is released
before anything else is computed. LIBSVM's SMO then needs a few thousand
iterations, each O(n). Predictions, including the in-sample ones the
calibration needs, are kernels against the support vectors only, in row blocks.
Above APPROX_ABOVE (20,000) views solver="auto" takes the approximate primal route
instead (Nystroem landmarks, the same one-class problem over explicit features: section 8.11,
learn/nystroem.py, learn/primal_solver.py), whose memory is linear in n.

Each ambiguity of the paper is a constructor flag; the defaults are the
documented choices (docs/algorithms.md: centred embedding, closeness confidences,
in-sample calibration, one gamma and mu per affordance, threshold from the ROC).
"""

from __future__ import annotations

from numbers import Integral, Real

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, _fit_context
from sklearn.model_selection import GroupKFold, KFold
from sklearn.svm import OneClassSVM
from sklearn.utils._param_validation import Interval, StrOptions
from sklearn.utils.validation import check_is_fitted

from ._confidence_api import ConfidenceMixin
from ._inputs import prediction_data, training_data
from .kernels import auto_degree, joint_gram, kernel_blocks
from .nystroem import landmark_kernel
from .primal_solver import solve_one_class_primal
from .threshold import roc_threshold

#: The squared constant coordinate lambda^2 appended to every centred label embedding
#: (docs/algorithms.md section 8.6); small, so that it only matters where rho would be <= 0.
OUTPUT_CONSTANT = 1e-3

#: solver="auto" solves the exact dual up to this many training views and the approximate
#: primal above (docs/algorithms.md section 8.11): the dual's Q takes 8 n^2 bytes, 3.2 GB at
#: 20,000 views, the largest size measured to fit in 4 GB (benchmarks/README.md, "Learning").
APPROX_ABOVE = 20_000


class JointSVM(ConfidenceMixin, ClassifierMixin, BaseEstimator):
    """Multi-label JointSVM (MMR) with per-label confidences (paper 1, section 3.2).

    Parameters (keyword-only)
    ----------
    degree : "auto" (default) or float > 0
        Degree d of the cosine-normalised polynomial input kernel k = kappa^d, where kappa
        is the normalised kernel of degree 1. "auto" scales it to the data, as
        scikit-learn's gamma="scale" does for the RBF kernel: d is chosen so that a
        training view's 10th nearest neighbour (among other objects' views when fit gets
        groups) gets kernel value AUTO_NEIGHBOUR_KERNEL (0.2) at the median
        (docs/algorithms.md section 8.8); the fitted degree_ is it. Our histograms'
        neighbours are close (kappa ~ 0.9: d ~ 15-26), generic count data's far
        (kappa ~ 0.46: d ~ 2).
    coef0 : float >= 0, default 0
        Offset of the polynomial kernel (<x, x'> + coef0)^degree. For L1-normalised
        144-bin histograms <x, x'> is about 0.01-0.02, so coef0 = 1 flattens the
        normalised kernel to 0.89-1.00 (1st-99th percentile on the shared corpus'
        views) and the model predicts the majority label vector.
    nu : float in (0, 1), default 0.5
        LIBSVM one-class nu; the MMR box bound is C = 1 / rho(nu) (large nu, small C).
    embedding : "centred" (default) or "paper"
        psi(y) = (s - m) / sqrt(T) with m the training mean of the signs s = 2y - 1, or m = 0.
    output_kernel : callable or None
        K(S1, S2) on {-1, +1} sign matrices returning a PSD (n1, n2) matrix; None
        is the linear kernel <s, s'> / T. "centred" centres it on the training set.
    decoding : "argmax" (default: the training label vector of largest joint score f(x, y),
        P1 eq. 2 literally, blind to the scale of raw), "candidates" (the training label
        vector nearest to raw) or "hypercube" (the nearest vertex of {-1, +1}^T,
        componentwise; linear output kernel only). With the paper's embedding "argmax" and
        "candidates" are the same (docs/algorithms.md section 8.7).
    bias : "none" (default) or "median" (post-hoc median bias added to raw).
    confidence_mode : "closeness" (default), "one_sided" or "literal"
        (docs/algorithms.md section 9.3).
    mu_logistic, sigma : float, default 0.5 and 0.1; location and scale of the logistic.
    calibration : "per_affordance" (default: one gamma, mu per affordance) or "scalar"
        (the paper's one gamma, mu).
    calibration_source : "in_sample" (paper) or "out_of_fold" (k-fold, by group when
        fit gets groups).
    threshold : "roc" (default) or a float in [0, 1]
        The confidence threshold of `predict`: "roc" picks it on the ROC of out-of-fold
        confidences (largest TPR - FPR; section 9.6), which costs n_calibration_folds more
        fits; a number is used as given.
    n_calibration_folds : int >= 2, default 5; folds for out-of-fold calibration and "roc".
    tol : float, default 1e-3; LIBSVM stopping tolerance (the primal route's L-BFGS tolerances
        scale with it: section 8.11).
    cache_size : float, default 500 (MB); LIBSVM kernel cache.
    shrinking : bool, default True; LIBSVM's shrinking heuristic.
    solver : "auto" (default), "dual" or "primal_approx"
        "dual": LIBSVM on the n x n matrix Q (exact; 8 n^2 bytes). "primal_approx": Nystroem
        features of the input kernel on n_components landmarks and the same one-class
        problem solved in the primal (docs/algorithms.md section 8.11; memory ~4 n
        n_components bytes). "auto": "dual" up to APPROX_ABOVE (20,000) training views.
    n_components : int >= 1, default 2000; landmarks of "primal_approx" (all rows when
        n_components >= n).
    random_state : int >= 0, default 0; seed of the landmark draw of "primal_approx".

    Attributes
    ----------
    degree_ : float, the kernel degree used (the given one, or the "auto" choice).
    support_ : (n_sv,) indices of the support vectors; dual_coef_ their b.
    C_ : float, the MMR box bound 1 / rho that nu gave.
    candidates_ : (n_candidates, T) the distinct training label vectors, sorted.
    label_mean_ : (T,) the mean sign vector m of the embedding (zeros for "paper").
    candidate_gram_ : (n_candidates, n_candidates) output Gram of the candidates (centred).
    support_codes_ : (n_sv,) each support vector's index into candidates_.
    gamma_, mu_ : (T,) calibration of eq. 3; bias_ : (T,) added to raw.
    threshold_ : float, the confidence threshold `predict` applies.
    n_iter_ : int, LIBSVM iterations (L-BFGS iterations for "primal_approx").
    solver_ : "dual" or "primal_approx", the solver used.
    support_, dual_coef_, support_inputs_, support_codes_: the dual's expansion ("dual" only).
    landmarks_ : (m, d) landmark inputs, landmark_coef_ : (m, n_candidates) the expansion
        raw(x) and f(x, c) are computed from ("primal_approx" only: per candidate c,
        sum_i b_i k(x_i, x) over training views of label vector c equals
        k_L(x) @ landmark_coef_[:, c]).
    """

    _parameter_constraints: dict = {
        "degree": [StrOptions({"auto"}), Interval(Real, 0, None, closed="neither")],
        "coef0": [Interval(Real, 0, None, closed="left")],
        "nu": [Interval(Real, 0, 1, closed="neither")],
        "embedding": [StrOptions({"centred", "paper"})],
        "output_kernel": [callable, None],
        "decoding": [StrOptions({"candidates", "argmax", "hypercube"})],
        "bias": [StrOptions({"none", "median"})],
        "confidence_mode": [StrOptions({"closeness", "one_sided", "literal"})],
        "mu_logistic": [Interval(Real, None, None, closed="neither")],
        "sigma": [Interval(Real, 0, None, closed="neither")],
        "calibration": [StrOptions({"scalar", "per_affordance"})],
        "calibration_source": [StrOptions({"in_sample", "out_of_fold"})],
        "threshold": [StrOptions({"roc"}), Interval(Real, 0, 1, closed="both")],
        "n_calibration_folds": [Interval(Integral, 2, None, closed="left")],
        "tol": [Interval(Real, 0, None, closed="neither")],
        "cache_size": [Interval(Real, 0, None, closed="neither")],
        "shrinking": ["boolean"],
        "solver": [StrOptions({"auto", "dual", "primal_approx"})],
        "n_components": [Interval(Integral, 1, None, closed="left")],
        "random_state": [Interval(Integral, 0, None, closed="left")],
    }

    def __init__(
        self,
        *,
        degree="auto",
        coef0=0.0,
        nu=0.5,
        embedding="centred",
        output_kernel=None,
        decoding="argmax",
        bias="none",
        confidence_mode="closeness",
        mu_logistic=0.5,
        sigma=0.1,
        calibration="per_affordance",
        calibration_source="in_sample",
        threshold="roc",
        n_calibration_folds=5,
        tol=1e-3,
        cache_size=500,
        shrinking=True,
        solver="auto",
        n_components=2000,
        random_state=0,
    ):
        self.degree = degree
        self.coef0 = coef0
        self.nu = nu
        self.embedding = embedding
        self.output_kernel = output_kernel
        self.decoding = decoding
        self.bias = bias
        self.confidence_mode = confidence_mode
        self.mu_logistic = mu_logistic
        self.sigma = sigma
        self.calibration = calibration
        self.calibration_source = calibration_source
        self.threshold = threshold
        self.n_calibration_folds = n_calibration_folds
        self.tol = tol
        self.cache_size = cache_size
        self.shrinking = shrinking
        self.solver = solver
        self.n_components = n_components
        self.random_state = random_state

    # ------------------------------------------------------------------ output space

    def _output_gram(self, S1: np.ndarray, S2: np.ndarray) -> np.ndarray:
        """The output kernel on {-1, +1} sign matrices, before centring."""
        if self.output_kernel is None:
            return (S1 @ S2.T) / S1.shape[1]
        gram = np.asarray(self.output_kernel(S1, S2), dtype=np.float64)
        if gram.shape != (len(S1), len(S2)):
            raise ValueError(
                f"output_kernel returned shape {gram.shape}, expected {(len(S1), len(S2))}"
            )
        return gram

    def _set_output_space(self, Y: np.ndarray) -> np.ndarray:
        """candidates_, label_mean_ and the centred output Gram of the candidates
        (docs/algorithms.md section 8.6); returns each sample's candidate index."""
        self.candidates_, codes = np.unique(Y, axis=0, return_inverse=True)
        codes = codes.reshape(-1)
        signs = 2.0 * self.candidates_ - 1.0
        gram = self._output_gram(signs, signs)
        if self.embedding == "centred":
            # Centring in the output feature space: phi(y) - mean_i phi(y_i), with the
            # training mean taken over samples, i.e. weighted by how often each candidate occurs.
            weights = np.bincount(codes, minlength=len(signs)) / len(codes)
            mean_row = gram @ weights
            gram = gram - mean_row[:, None] - mean_row[None, :] + weights @ mean_row
            # Centred embeddings sum to zero over the training set, which can put the origin in
            # the convex hull of the joint features, where the one-class solver finds no
            # rho > 0 for any nu. A constant coordinate in every embedding keeps it out (section
            # 8.6: with Kx >= 0 the hull then has no point at the origin); being the same for
            # every candidate, it changes no decoding.
            gram += OUTPUT_CONSTANT
            self.label_mean_ = weights @ signs
        else:
            self.label_mean_ = np.zeros(Y.shape[1])
        self.candidate_gram_ = gram
        return codes

    def _embedding(self, signs: np.ndarray) -> np.ndarray:
        """psi of sign vectors under the linear output kernel, (n, T)."""
        return (signs - self.label_mean_) / np.sqrt(self.n_labels_)

    # ------------------------------------------------------------------ fit

    @_fit_context(prefer_skip_nested_validation=True)
    def fit(self, X, Y, groups=None):
        """Fit on descriptors X (n, d) and binary label matrix Y (n, T) in {0, 1}.

        groups : optional object ids; out-of-fold calibration and the ROC threshold then
            hold out whole objects (GroupKFold), as an unseen object would be.
        """
        if self.decoding == "hypercube" and self.output_kernel is not None:
            raise ValueError("decoding='hypercube' needs the linear output kernel")
        if not np.isfinite(self.coef0):
            raise ValueError(f"coef0 must be a finite number >= 0, got {self.coef0!r}")
        X, Y = training_data(self, X, Y)
        if groups is not None and np.shape(groups) != (len(X),):
            raise ValueError("groups must have one entry per sample")
        self.degree_ = (
            auto_degree(X, coef0=self.coef0, groups=groups)
            if self.degree == "auto"
            else float(self.degree)
        )
        self.solver_ = self._solver_for(len(X))
        # The primal route's landmark kernel of every row is computed once: the held-out
        # fits take its rows (the landmarks are a feature map drawn without labels).
        landmarks = None
        if self.solver_ == "primal_approx":
            landmarks = landmark_kernel(
                X,
                self.n_components,
                degree=self.degree_,
                coef0=self.coef0,
                seed=self.random_state,
            )
        out_of_fold = self.calibration_source == "out_of_fold"
        in_sample = self._fit_model(X, Y, in_sample=not out_of_fold, landmarks=landmarks)
        held_out = None
        if out_of_fold or self.threshold == "roc":
            # After the whole fit: the primal route's held-out fits start from its solution.
            held_out = self._out_of_fold(X, Y, groups, landmarks)
        self._fit_calibration(*(held_out if out_of_fold else in_sample))
        if self.threshold == "roc":
            self.threshold_ = roc_threshold(Y, self._confidence(*held_out))
        else:
            self.threshold_ = float(self.threshold)
        return self

    def _solver_for(self, n_samples: int) -> str:
        if self.solver != "auto":
            return self.solver
        return "dual" if n_samples <= APPROX_ABOVE else "primal_approx"

    def _fit_model(
        self, X: np.ndarray, Y: np.ndarray, *, in_sample: bool, landmarks=None, start=None
    ):
        """Solve the MMR on L1-normalised X (the dual, or the primal over `landmarks`, a
        LandmarkKernel of these rows, when X may be None); return the in-sample (raw,
        inferred) when asked or when the median bias needs them (computed once for both)."""
        self.n_labels_ = Y.shape[1]
        codes = self._set_output_space(Y)
        if landmarks is None:
            self._solve_dual(X, codes)
        else:
            self._solve_primal(landmarks, codes, start)
        self.bias_ = np.zeros(self.n_labels_)
        if self.bias == "none" and not in_sample:
            return None
        raw, joint_scores = self._raw_and_scores(X, landmarks)
        if self.bias == "median":
            psi = self._embedding(2.0 * Y - 1.0)
            self.bias_ = np.median(psi - raw, axis=0)
            raw += self.bias_
        return raw, self._decode(raw, joint_scores)

    def _solve_dual(self, X: np.ndarray, codes: np.ndarray) -> None:
        """LIBSVM's one-class solver on Q (section 8.3): the support vectors' expansion."""
        Q = joint_gram(X, codes, self.candidate_gram_, degree=self.degree_, coef0=self.coef0)
        solver = OneClassSVM(
            kernel="precomputed",
            nu=self.nu,
            tol=self.tol,
            cache_size=self.cache_size,
            shrinking=self.shrinking,
        ).fit(Q)
        del Q  # 3.2 GB at 20,000 views: gone before the predictions below
        rho = float(solver.offset_[0])
        self._check_rho(rho)
        support = solver.support_
        self.support_ = support
        self.dual_coef_ = solver.dual_coef_[0] / rho  # b = alpha / rho on the support
        self.C_ = 1.0 / rho
        self.n_iter_ = int(solver.n_iter_)
        self.support_inputs_ = X[support]
        self.support_codes_ = codes[support]

    def _check_rho(self, rho: float) -> None:
        if not rho > 0:
            # The origin lies in the convex hull of the joint features psi(y) x phi(x) (e.g.
            # equal descriptors with opposite labels): the nu-solution is the C = inf one.
            raise ValueError(
                f"JointSVM: the one-class solver returned rho = {rho:.3g} <= 0 at "
                f"nu={self.nu}: the training views' joint features are not "
                "separable from the origin (near-identical descriptors with "
                "conflicting label vectors?), so the MMR bound C = 1/rho is "
                "infinite; lower nu or raise the kernel degree"
            )

    def _solve_primal(self, landmarks, codes: np.ndarray, start=None) -> None:
        """The one-class problem in the primal over Nystroem features (section 8.11): the
        expansion over the landmarks. The output features are a factor of the candidates'
        output Gram (candidate_gram_ = F F^T), so the joint features' inner products are
        the Nystroem Kx times the exact Ky."""
        values, vectors = np.linalg.eigh(self.candidate_gram_)
        keep = values > 1e-12 * max(values.max(), 0.0)
        factor = vectors[:, keep] * np.sqrt(values[keep])
        if start is not None:  # (candidates, their scores F W, rho) of a superset's solution
            candidates, scores, start_rho = start
            index = [_row_index(candidates, c) for c in self.candidates_]
            W0 = np.linalg.lstsq(factor, scores[index], rcond=None)[0]
            start = np.concatenate([W0.ravel(), [start_rho]])
        alpha, rho, self.n_iter_, theta = solve_one_class_primal(
            landmarks, factor[codes], self.nu, tol=self.tol, start=start
        )
        # Kept for the held-out fits' start: the per-candidate score map is independent of the
        # output factor's basis, which differs between folds.
        W = theta[:-1].reshape(factor.shape[1], -1)
        self._primal_solution = (self.candidates_, factor @ W, theta[-1])
        self._check_rho(rho)
        beta = alpha / rho
        # sum_i b_i k(x_i, x) over the views of candidate c is k_L(x) P^T P sum_i b_i k_L(x_i).
        per_candidate = np.zeros((len(codes), len(self.candidates_)))
        per_candidate[np.arange(len(codes)), codes] = beta
        sums = landmarks.transposed_product(per_candidate)
        P = landmarks.projection
        self.landmarks_ = landmarks.landmarks
        self.landmark_coef_ = P.T @ (P @ sums)
        self.C_ = 1.0 / rho

    def _expansion(self):
        """(inputs, weights of raw (len(inputs), T), weights of the joint scores
        (len(inputs), n_candidates) or None): raw(x) = k(x, inputs) @ weights + bias_."""
        user_kernel = self.output_kernel is not None
        if getattr(self, "solver_", "dual") == "dual":
            support_psi = self._embedding(2.0 * self.candidates_[self.support_codes_] - 1.0)
            weights = self.dual_coef_[:, None] * support_psi
            candidate_weights = (
                self.dual_coef_[:, None] * self.candidate_gram_[self.support_codes_]
                if user_kernel
                else None
            )
            return self.support_inputs_, weights, candidate_weights
        coef = self.landmark_coef_
        weights = coef @ self._embedding(2.0 * self.candidates_ - 1.0)
        return self.landmarks_, weights, coef @ self.candidate_gram_ if user_kernel else None

    def _raw_and_scores(self, X: np.ndarray, landmark_kernel=None):
        """raw(x) (P1 eq. 1, (n, T), with bias_) and, for a user output kernel, the joint
        scores f(x, c) = sum_i b_i Ky(y_i, c) k(x_i, x) of the candidates ((n, n_candidates);
        None for the linear kernel, whose scores follow from raw). Kernels against the
        support vectors (or landmarks), in row blocks; landmark_kernel: those kernels already
        computed (a LandmarkKernel of the primal route's training rows; X may then be
        None)."""
        inputs, weights, candidate_weights = self._expansion()
        n = len(X) if landmark_kernel is None else len(landmark_kernel)
        raw = np.empty((n, self.n_labels_))
        joint = None
        if candidate_weights is not None:
            joint = np.empty((n, len(self.candidates_)))
        blocks = (
            kernel_blocks(X, inputs, degree=self.degree_, coef0=self.coef0)
            if landmark_kernel is None
            else landmark_kernel.blocks()
        )
        for rows, block in blocks:
            raw[rows] = block @ weights
            if joint is not None:
                joint[rows] = block @ candidate_weights
        raw += self.bias_
        return raw, joint

    def _decode(self, raw: np.ndarray, joint_scores) -> np.ndarray:
        """Inferred 0/1 label vectors (P1 eq. 2): the candidate whose embedding is nearest
        to the prediction, argmax_c f(x, c) - Ky(c, c) / 2, or ("argmax") of largest f(x, c)."""
        if self.decoding == "hypercube":
            # The nearest vertex, componentwise: s_t = sign(m_t + sqrt(T) raw_t).
            return (self.label_mean_ + np.sqrt(self.n_labels_) * raw > 0).astype(np.int8)
        if joint_scores is None:
            joint_scores = raw @ self._embedding(2.0 * self.candidates_ - 1.0).T
        if self.decoding == "candidates":
            joint_scores = joint_scores - 0.5 * np.diag(self.candidate_gram_)
        return self.candidates_[np.argmax(joint_scores, axis=1)]  # ties: first candidate

    def _fit_calibration(self, raw: np.ndarray, inferred: np.ndarray) -> None:
        """gamma, mu of P1 eq. 3 (least squares) from in-sample or out-of-fold predictions."""
        if self.calibration == "scalar":
            gamma, mu = _least_squares(raw.ravel(), inferred.ravel())
            self.gamma_ = np.full(self.n_labels_, gamma)
            self.mu_ = np.full(self.n_labels_, mu)
        else:
            fits = [_least_squares(raw[:, t], inferred[:, t]) for t in range(self.n_labels_)]
            self.gamma_ = np.array([g for g, _ in fits])
            self.mu_ = np.array([m for _, m in fits])

    def _out_of_fold(self, X, Y, groups, landmarks=None):
        """(raw, inferred) of each sample from a model fitted without its fold."""
        folds = int(self.n_calibration_folds)
        if groups is not None:
            groups = np.asarray(groups)
            folds = min(folds, len(np.unique(groups)))
            if folds < 2:
                raise ValueError("held-out folds need at least 2 groups")
            splits = GroupKFold(n_splits=folds).split(X, Y, groups)
        else:
            splits = KFold(n_splits=min(folds, len(X)), shuffle=False).split(X)
        raw = np.zeros(Y.shape)
        inferred = np.zeros(Y.shape, dtype=np.int8)
        params = {**self.get_params(), "degree": self.degree_}  # the degree of the whole set
        for train, test in splits:
            model = JointSVM(**params)
            model.degree_ = self.degree_
            model.solver_ = self.solver_  # the whole set's solver, whatever the fold's size
            if landmarks is None:
                model._fit_model(X[train], Y[train], in_sample=False)
                raw[test], joint = model._raw_and_scores(X[test])
            else:
                # The primal route needs only the rows' landmark kernels, not a copy of X.
                start = self._fold_start(len(train) / len(X))
                fold = landmarks.take(train)
                model._fit_model(None, Y[train], in_sample=False, landmarks=fold, start=start)
                del fold
                raw[test], joint = model._raw_and_scores(None, landmarks.take(test))
            inferred[test] = model._decode(raw[test], joint)
        # This model's own fit (on all samples) is made after; only the calibration or the
        # threshold come from the folds.
        return raw, inferred

    def _fold_start(self, fraction: float):
        """The whole fit's primal solution scaled to a fold with `fraction` of the rows
        (W = sum_i alpha_i z_i and rho grow with the rows)."""
        candidates, scores, rho = self._primal_solution
        return candidates, scores * fraction, rho * fraction

    # ------------------------------------------------------------------ predict

    def _predict_parts(self, X) -> tuple[np.ndarray, np.ndarray]:
        X = prediction_data(self, X, "C_")
        raw, joint = self._raw_and_scores(X)
        return raw, self._decode(raw, joint)

    def _confidence(self, raw: np.ndarray, inferred: np.ndarray) -> np.ndarray:
        """s_t = p_t * u_t(y_inf) (P1 eqs. 4-6) from raw predictions and inferred labels."""
        eta = inferred - self.gamma_ * raw - self.mu_
        z = {"closeness": np.abs(eta), "one_sided": eta, "literal": -eta}[self.confidence_mode]
        p = 1.0 / (1.0 + np.exp(np.clip((z - self.mu_logistic) / self.sigma, -700, 700)))
        return p * inferred

    def decision_function(self, X) -> np.ndarray:
        """Raw predictions raw(x) (P1 eq. 1), shape (n, T)."""
        return self._predict_parts(X)[0]

    def predict_inferred(self, X) -> np.ndarray:
        """Inferred label vectors y_inf(x) in {0, 1} (P1 eq. 2), shape (n, T)."""
        return self._predict_parts(X)[1]

    def predict(self, X, threshold: float | None = None) -> np.ndarray:
        """The inferred labels whose confidence reaches `threshold` (default: threshold_,
        the model's ROC-chosen threshold), as a 0/1 matrix (n, T)."""
        check_is_fitted(self, "threshold_")
        return super().predict(X, self.threshold_ if threshold is None else threshold)

    def predict_confidence(self, X) -> np.ndarray:
        """Per-affordance scores s_t = p_t * u_t(y_inf) in [0, 1] (P1 eq. 6), shape (n, T)."""
        return self._confidence(*self._predict_parts(X))

    def predict_scores(self, X) -> np.ndarray:
        """Presence score of every affordance, (n, T) in (0, 1): eq. 5's logistic (location
        mu_logistic, scale sigma) of the calibrated raw value gamma_t raw_t + mu_t, which eq. 3
        fits to the 0/1 scale. Unlike `predict_confidence` it is not zeroed for affordances
        outside the inferred vector, so it ranks objects by any one affordance. It increases
        with raw_t where gamma_t > 0, as the least-squares fit gives whenever raw_t and the
        inferred labels go together; an affordance constant in training gets a constant."""
        raw, _ = self._predict_parts(X)
        z = (self.gamma_ * raw + self.mu_ - self.mu_logistic) / self.sigma
        return 1.0 / (1.0 + np.exp(np.clip(-z, -700, 700)))


def _row_index(rows: np.ndarray, row: np.ndarray) -> int:
    """The index of `row` among the rows of a 2-D array (it must be there)."""
    return int(np.flatnonzero((rows == row).all(axis=1))[0])


def _least_squares(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """(gamma, mu) minimising ||y - gamma x - mu||^2 (P1 eq. 3 with argmin)."""
    variance = np.var(x)
    if variance <= 0:
        return 0.0, float(np.mean(y))
    gamma = float(np.mean((x - x.mean()) * (y - y.mean())) / variance)
    return gamma, float(y.mean() - gamma * x.mean())
