"""The BGe score (Gaussian networks) as a pgmpy structure score.

pgmpy 1.1.2 has no BGe (docs/algorithms.md section 13.9 item 1), the score P2
uses for its Gaussian network (docs/algorithms.md section 13.4): the marginal
likelihood of the data under a normal-Wishart prior, which is score-equivalent
(Markov-equivalent DAGs score the same). We follow the corrected form of
Kuipers, Moffa & Heckerman (2014).

For a variable subset Y, ``|Y| = l``, of the n variables, with N rows::

    log p(D_Y) = (l/2) log(a_mu / (N + a_mu)) - (N l / 2) log(pi)
                 + log G_l((N + a_w - n + l) / 2) - log G_l((a_w - n + l) / 2)
                 + ((a_w - n + l) / 2) log det T_YY - ((N + a_w - n + l) / 2) log det R_YY

with ``T = t I``, ``t = a_mu (a_w - n - 1) / (a_mu + 1)`` and
``R = T + S_N + (N a_mu / (N + a_mu)) (nu - xbar)(nu - xbar)^T`` (S_N the
centred scatter matrix). The local score is
``BGe(X | Pa) = log p(D_{Pa + X}) - log p(D_Pa)``, ``log p(D_{}) = 0``.

Design decisions
----------------
* Columns are standardised first (zero mean, unit sd), because ``T = t I``
  is not scale-invariant. The default prior mean ``nu`` is the sample mean
  (0 after standardising), as in bnlearn; ``standardize=False`` scores the
  data as given, which is bnlearn's ``bge`` (tests/test_bayes_reference.py).
* Under x' = D x + c (D diagonal), with nu' = D nu + c and T' = D T D,
  R' = D R D, so log p(D'_Y) = log p(D_Y) - N sum_{i in Y} log|d_i| and a
  local score changes by -N log|d_X| (the log-Jacobian); ``prior_scale``
  takes such a T.
* ``R`` and the constant terms are computed once; a local score is two
  log-determinants of small sub-matrices (Cholesky), so a structure search
  with BGe costs far less than with pgmpy's GLM-based ``bic-g``.
* Only the set of parents matters: local scores are cached on
  (node, frozenset of parents) (:class:`~affordpcl.bayes.local_scores.IndexedScore`)
  and log p(D_Y) on the sorted subset.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.special import multigammaln

from .local_scores import IndexedScore


class BGe(IndexedScore):
    """Bayesian Gaussian equivalent score (normal-Wishart marginal likelihood).

    Parameters
    ----------
    data : pandas.DataFrame
        Continuous (float) columns only.
    alpha_mu : float, default 1
        Prior precision multiplier of the mean (imaginary sample size for nu).
    alpha_w : float, optional
        Wishart degrees of freedom, > n + 1. Default n + 2 (bnlearn's).
    nu : array-like, optional
        Prior mean (of the standardised variables when `standardize`).
        Default: the sample mean.
    standardize : bool, default True
        Standardise the columns before scoring (recommended; see the module
        docstring).
    prior_scale : array-like (n, n), optional
        The prior scale matrix T (symmetric positive definite). Default
        ``t I`` with ``t = alpha_mu (alpha_w - n - 1) / (alpha_mu + 1)``.

    Use an instance as ``scoring_method`` of pgmpy's ``HillClimbSearch`` or
    ``GES``.
    """

    _tags = {
        "name": "bge",
        "supported_datatype": "continuous",
        "default_for": None,
        "is_parameteric": False,
    }

    def __init__(
        self,
        data,
        alpha_mu: float = 1.0,
        alpha_w: float | None = None,
        nu=None,
        standardize: bool = True,
        prior_scale=None,
    ):
        super().__init__(data)
        x = self.data.to_numpy(dtype=np.float64)
        if not np.isfinite(x).all():
            raise ValueError("BGe: the data must be finite floats")
        n_rows, n_vars = x.shape
        if n_rows < 2:
            raise ValueError("BGe needs at least 2 rows")
        if standardize:
            sd = x.std(axis=0)
            if np.any(sd == 0):
                raise ValueError(
                    f"BGe: constant column(s) {[c for c, s in zip(self.variables, sd) if s == 0]}"
                )
            x = (x - x.mean(axis=0)) / sd
        alpha_w = n_vars + 2.0 if alpha_w is None else float(alpha_w)
        if alpha_mu <= 0 or alpha_w <= n_vars + 1:
            raise ValueError(f"BGe: need alpha_mu > 0 and alpha_w > n + 1 = {n_vars + 1}")
        mean = x.mean(axis=0)
        nu = mean if nu is None else np.asarray(nu, dtype=np.float64).reshape(n_vars)
        self.alpha_mu, self.alpha_w, self.nu = float(alpha_mu), alpha_w, nu
        self.x_ = x
        centred = x - mean
        self.t_ = alpha_mu * (alpha_w - n_vars - 1) / (alpha_mu + 1)
        if prior_scale is None:
            self.T_ = self.t_ * np.eye(n_vars)
        else:
            self.T_ = np.asarray(prior_scale, dtype=np.float64)
            if self.T_.shape != (n_vars, n_vars) or not np.allclose(self.T_, self.T_.T):
                raise ValueError(f"BGe: prior_scale must be a symmetric {n_vars} x {n_vars} matrix")
        shift = (nu - mean)[:, None]
        self.R_ = (
            self.T_
            + centred.T @ centred
            + (n_rows * alpha_mu / (n_rows + alpha_mu)) * (shift @ shift.T)
        )
        self.n_vars_ = n_vars
        self._cached_log_marginal = lru_cache(maxsize=None)(self._log_marginal)

    def log_marginal(self, columns) -> float:
        """log p(D_Y) for the variable subset `columns` (names)."""
        return self._cached_log_marginal(tuple(sorted(self.index_[c] for c in columns)))

    def _log_marginal(self, subset: tuple) -> float:
        n_subset = len(subset)
        if n_subset == 0:
            return 0.0
        n_rows, n_vars, a_mu, a_w = self.n_rows_, self.n_vars_, self.alpha_mu, self.alpha_w
        dof = a_w - n_vars + n_subset
        r_yy = self.R_[np.ix_(subset, subset)]
        log_det_r = _log_det(r_yy)
        log_det_t = _log_det(self.T_[np.ix_(subset, subset)])
        return float(
            0.5 * n_subset * np.log(a_mu / (n_rows + a_mu))
            - 0.5 * n_rows * n_subset * np.log(np.pi)
            + multigammaln(0.5 * (n_rows + dof), n_subset)
            - multigammaln(0.5 * dof, n_subset)
            + 0.5 * dof * log_det_t
            - 0.5 * (n_rows + dof) * log_det_r
        )

    def _constant(self, n_subset: int) -> float:
        """The terms of log p(D_Y) that depend on |Y| only."""
        n_rows, a_mu = self.n_rows_, self.alpha_mu
        dof = self.alpha_w - self.n_vars_ + n_subset
        return float(
            0.5 * n_subset * np.log(a_mu / (n_rows + a_mu))
            - 0.5 * n_rows * n_subset * np.log(np.pi)
            + multigammaln(0.5 * (n_rows + dof), n_subset)
            - multigammaln(0.5 * dof, n_subset)
        )

    def _log_marginal_plus_each(self, subset: list, extra: list) -> np.ndarray:
        """log p(D_{subset + x}) for every x in `extra`, by Schur complements of R and T."""
        dof = self.alpha_w - self.n_vars_ + len(subset) + 1
        log_dets = [_log_det_plus_each(m, subset, extra) for m in (self.R_, self.T_)]
        return (
            self._constant(len(subset) + 1)
            + 0.5 * dof * log_dets[1]
            - 0.5 * (self.n_rows_ + dof) * log_dets[0]
        )

    def scores_with_one_more(self, child: int, parents: frozenset, candidates) -> np.ndarray:
        """``score_of(child, parents | {x})`` for every candidate x at once (two Schur
        complements per x instead of two Cholesky factorisations); cached values are kept."""
        if not len(candidates):
            return np.empty(0)
        base = sorted(parents)
        values = self._log_marginal_plus_each(
            sorted([*base, child]), list(candidates)
        ) - self._log_marginal_plus_each(base, list(candidates))
        return np.array(
            [
                self._cache.setdefault((child, parents | {x}), float(v))
                for x, v in zip(candidates, values)
            ]
        )

    def _compute(self, child: int, parents: tuple) -> float:
        return self._cached_log_marginal(tuple(sorted((*parents, child)))) - (
            self._cached_log_marginal(parents)
        )


def _log_det_plus_each(matrix: np.ndarray, subset: list, extra: list) -> np.ndarray:
    """log det matrix[S + x, S + x] for every x in `extra` (S = `subset`, x not in S)."""
    schur = matrix[extra, extra].copy()
    base = 0.0
    if subset:
        m_ss, m_sx = matrix[np.ix_(subset, subset)], matrix[np.ix_(subset, extra)]
        schur -= np.einsum("si,si->i", m_sx, np.linalg.solve(m_ss, m_sx))
        base = _log_det(m_ss)
    if np.any(schur <= 0):
        raise ValueError("BGe: a prior scale or posterior matrix is not positive definite")
    return base + np.log(schur)


def _log_det(matrix: np.ndarray) -> float:
    try:
        return 2.0 * float(np.log(np.diag(np.linalg.cholesky(matrix))).sum())
    except np.linalg.LinAlgError:
        raise ValueError(
            "BGe: a prior scale or posterior matrix is not positive definite"
        ) from None
