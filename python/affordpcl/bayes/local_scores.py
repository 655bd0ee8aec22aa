"""Decomposable likelihood scores from sufficient statistics computed once: discrete, Gaussian
and conditional linear Gaussian (CLG), each as log-likelihood, BIC or AIC.

pgmpy computes every local score from the data frame again (pandas group-bys, a statsmodels
GLM or per-group covariances), which made structure learning on alarm or on 100 continuous
columns take minutes. Here a local score is a few numpy operations on integer codes or on one
cross-product matrix, and each (node, parent set) is computed once per scorer
(:meth:`IndexedScore.score_of`, keyed on a frozenset: the order of parents never matters).

Conventions (bnlearn's, checked against bnlearn 4.9 in tests/test_bayes_reference.py)
----------------------------------------------------------------------------------
* Log scale, larger is better. ``bic = loglik - (k / 2) log N`` and ``aic = loglik - k``.
* Discrete node, discrete parents (q joint configurations, r states):
  ``loglik = sum_jk N_jk log(N_jk / N_j)``, ``k = q (r - 1)``. r and q count the states that
  occur in the data (pgmpy's convention, kept so that learned graphs do not change; bnlearn
  counts factor levels, which are the same on its data sets).
* Continuous node: one least-squares regression on its continuous parents (with intercept) per
  configuration of its discrete parents, ``k = q (|Z| + 2)`` (intercept, slopes, variance).
  The log-likelihood uses the maximum-likelihood residual variance ``RSS_j / N_j`` (the
  maximised likelihood that BIC and AIC are defined with). bnlearn evaluates the density with
  the unbiased ``RSS_j / (N_j - |Z| - 1)`` instead, which gives
  ``sum_j [-(N_j / 2) log(N_j / (N_j - |Z| - 1)) + (|Z| + 1) / 2]`` less (about 5e-5 per node
  at N = 5000); the reference test converts. pgmpy's CG scores use the unbiased covariance of
  (node, parents) per configuration, plus a 1e-6 jitter and a 1e-8 density floor, so they
  differ from both by ~1e-3 per node.
* A configuration with 1 to |Z| + 1 rows leaves the variance unidentifiable (the likelihood is
  unbounded): such a parent set scores -inf, so a search never picks it. Residual variances are
  floored at (1e-6 sd)^2, as the fitted model does (clg.SD_FLOOR), so deterministic relations
  keep a finite score. A continuous parent of a discrete node is outside the CLG family and a
  ``ValueError``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from pgmpy.structure_score import BaseStructureScore

from .clg import SD_FLOOR

PENALTIES = ("loglik", "bic", "aic")
LOG_2PI = float(np.log(2.0 * np.pi))


class IndexedScore(BaseStructureScore):
    """A pgmpy structure score whose local scores are keyed on column indices.

    Subclasses implement ``_compute(child, parents)`` (ints, parents a sorted tuple);
    :meth:`score_of` caches it. ``local_score(name, parent_names)`` (pgmpy's interface, used by
    GES) maps names to indices.
    """

    _tags = {
        "name": "indexed",
        "supported_datatype": None,
        "default_for": None,
        "is_parameteric": False,
    }

    def __init__(self, data: pd.DataFrame):
        super().__init__(data)
        self.columns_ = list(data.columns)
        self.index_ = {name: k for k, name in enumerate(self.columns_)}
        self.n_rows_ = len(data)
        self._cache = {}

    def score_of(self, child: int, parents: frozenset) -> float:
        """The local score of column `child` given the column indices `parents` (cached)."""
        key = (child, parents)
        value = self._cache.get(key)
        if value is None:
            value = self._cache[key] = float(self._compute(child, tuple(sorted(parents))))
        return value

    def scores_with_one_more(self, child: int, parents: frozenset, candidates) -> np.ndarray:
        """``score_of(child, parents | {x})`` for every x in `candidates` (a search's additions;
        subclasses may compute them at once)."""
        return np.array([self.score_of(child, parents | {x}) for x in candidates], float)

    def _local_score(self, variable, parents) -> float:
        return self.score_of(self.index_[variable], frozenset(self.index_[p] for p in parents))

    def _compute(self, child: int, parents: tuple) -> float:
        """The uncached local score: what each score (Gaussian, discrete, CLG) defines."""
        raise NotImplementedError(f"{type(self).__name__} does not define its local score")


def _penalty_weight(penalty: str, n_rows: int) -> float:
    if penalty not in PENALTIES:
        raise ValueError(f"penalty must be one of {PENALTIES}, not {penalty!r}")
    return {"loglik": 0.0, "bic": 0.5 * np.log(n_rows), "aic": 1.0}[penalty]


def _is_discrete(dtype) -> bool:
    """Categorical, boolean or text columns are discrete; numbers continuous."""
    return (
        isinstance(dtype, pd.CategoricalDtype)
        or pd.api.types.is_bool_dtype(dtype)
        or not pd.api.types.is_numeric_dtype(dtype)
    )


def _observed_codes(column: pd.Series) -> tuple:
    """(codes 0..r-1 over the states that occur, r)."""
    states, codes = np.unique(np.asarray(column.astype(str)), return_inverse=True)
    return codes.astype(np.int64), len(states)


def _sum_n_log_n(counts: np.ndarray) -> float:
    counts = counts[counts > 0].astype(np.float64)
    return float(np.dot(counts, np.log(counts)))


class LikelihoodScore(IndexedScore):
    """Log-likelihood, BIC or AIC of a discrete, Gaussian or CLG network (see the module
    docstring).

    Parameters
    ----------
    data : pandas.DataFrame
        Categorical, boolean and text columns are discrete, numeric ones continuous (finite).
    penalty : {"loglik", "bic", "aic"}
    """

    def __init__(self, data: pd.DataFrame, penalty: str = "bic"):
        super().__init__(data)
        self.weight_ = _penalty_weight(penalty, self.n_rows_)
        self.penalty = penalty
        self.discrete_ = {}  # column index -> (codes, number of observed states)
        continuous = []
        for k, name in enumerate(self.columns_):
            if _is_discrete(data[name].dtype):
                self.discrete_[k] = _observed_codes(data[name])
            else:
                continuous.append(k)
        x = data.iloc[:, continuous].to_numpy(dtype=np.float64) if continuous else None
        self.position_ = {k: i for i, k in enumerate(continuous)}
        if x is not None:
            if not np.isfinite(x).all():
                raise ValueError("the continuous columns must be finite")
            # Standardised once: the regressions below are then well conditioned whatever the
            # units, and every Gaussian local score without discrete parents reads the one
            # cross-product matrix (its RSS is converted back to the column's units).
            self.mean_, self.sd_ = x.mean(axis=0), x.std(axis=0)
            self.sd_[self.sd_ == 0] = 1.0
            self.z_ = (x - self.mean_) / self.sd_
            self.cross_ = self.z_.T @ self.z_

    def scores_with_one_more(self, child: int, parents: frozenset, candidates) -> np.ndarray:
        """As the base class, at once for a continuous child whose parents and candidates are
        continuous: with partial cross-products given the parents P,
        ``RSS(Y | P + x) = S_YY.P - S_xY.P^2 / S_xx.P`` (one solve instead of one per x).
        Values already cached are kept, so a parent set always has one score."""
        fast = (
            child not in self.discrete_
            and not any(p in self.discrete_ for p in parents)
            and not any(x in self.discrete_ for x in candidates)
        )
        if not fast or not len(candidates):
            return super().scores_with_one_more(child, parents, candidates)
        y, xs = self.position_[child], [self.position_[x] for x in candidates]
        ps = [self.position_[p] for p in sorted(parents)]
        c = self.cross_
        s_xy, s_xx, s_yy = c[xs, y], c[xs, xs], c[y, y]
        if ps:
            c_pp = c[np.ix_(ps, ps)]
            c_px, c_py = c[np.ix_(ps, xs)], c[ps, y]
            a_x, a_y = _solve(c_pp, c_px), _solve(c_pp, c_py)
            s_xy = s_xy - c_px.T @ a_y
            s_xx = s_xx - np.einsum("pi,pi->i", c_px, a_x)
            s_yy = s_yy - c_py @ a_y
        with np.errstate(divide="ignore", invalid="ignore"):
            rss = np.where(s_xx > 1e-12 * self.n_rows_, s_yy - s_xy**2 / s_xx, s_yy)
        rss = np.maximum(rss, SD_FLOOR**2 * self.n_rows_)
        n_coef = len(ps) + 2
        values = (
            self._gaussian_loglik(rss, self.n_rows_)
            - self.n_rows_ * np.log(self.sd_[y])
            - self.weight_ * (n_coef + 1)
        )
        out = np.empty(len(candidates))
        for k, x in enumerate(candidates):
            key = (child, parents | {x})
            out[k] = self._cache.setdefault(key, float(values[k]))
        return out

    # --- discrete child -----------------------------------------------------------------
    def _configurations(self, parents) -> tuple:
        """(configuration index per row, number of configurations) of discrete parents."""
        config, q = np.zeros(self.n_rows_, np.int64), 1
        for p in parents:
            codes, r = self.discrete_[p]
            config, q = config * r + codes, q * r
        return config, q

    def _discrete(self, child, parents) -> float:
        if any(p not in self.discrete_ for p in parents):
            raise ValueError(
                f"{self.columns_[child]!r} is discrete: a continuous parent is outside the CLG "
                "family"
            )
        codes, r = self.discrete_[child]
        config, q = self._configurations(parents)
        joint = config * r + codes
        if q * r <= 4 * self.n_rows_:
            cells, margins = np.bincount(joint, minlength=q * r), np.bincount(config, minlength=q)
        else:  # many configurations: count only those that occur
            cells, margins = (
                np.unique(joint, return_counts=True)[1],
                np.unique(config, return_counts=True)[1],
            )
        loglik = _sum_n_log_n(cells) - _sum_n_log_n(margins)
        return loglik - self.weight_ * q * (r - 1)

    # --- continuous child -----------------------------------------------------------------
    def _gaussian_loglik(self, rss: np.ndarray, n: np.ndarray) -> np.ndarray:
        return -0.5 * n * (LOG_2PI + np.log(rss / n) + 1.0)

    def _continuous(self, child, parents) -> float:
        discrete = [p for p in parents if p in self.discrete_]
        cont = [self.position_[p] for p in parents if p not in self.discrete_]
        y = self.position_[child]
        sd_y = self.sd_[y]
        floor = SD_FLOOR**2  # a variance in standardised units (sd 1)
        n_coef = len(cont) + 1
        if not discrete:
            rss = self.cross_[y, y]
            if cont:
                c_zz = self.cross_[np.ix_(cont, cont)]
                c_zy = self.cross_[cont, y]
                rss = rss - c_zy @ _solve(c_zz, c_zy)
            rss = max(rss, floor * self.n_rows_)
            loglik = self._gaussian_loglik(rss, self.n_rows_) - self.n_rows_ * np.log(sd_y)
            return float(loglik - self.weight_ * (n_coef + 1))
        config, q = self._configurations(discrete)
        groups, inverse, sizes = np.unique(config, return_inverse=True, return_counts=True)
        if np.any(sizes < n_coef + 1):
            return -np.inf  # some configuration cannot identify its variance
        design = np.column_stack([np.ones(self.n_rows_), self.z_[:, cont], self.z_[:, y]])
        m = design.shape[1]
        # per-configuration cross-products of [1, Z, y]: one weighted bincount per entry
        products = np.empty((len(groups), m, m))
        for i in range(m):
            for j in range(i, m):
                products[:, i, j] = products[:, j, i] = np.bincount(
                    inverse, weights=design[:, i] * design[:, j], minlength=len(groups)
                )
        x_x, x_y = products[:, :-1, :-1], products[:, :-1, -1]
        try:
            beta = np.linalg.solve(x_x, x_y[:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:  # collinear parents within a configuration
            beta = np.einsum("gij,gj->gi", np.linalg.pinv(x_x), x_y)
        rss = products[:, -1, -1] - np.einsum("gi,gi->g", x_y, beta)
        rss = np.maximum(rss, floor * sizes)
        loglik = self._gaussian_loglik(rss, sizes).sum() - self.n_rows_ * np.log(sd_y)
        return float(loglik - self.weight_ * q * (n_coef + 1))

    def _compute(self, child, parents) -> float:
        if child in self.discrete_:
            return self._discrete(child, parents)
        return self._continuous(child, parents)


def _solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a^-1 b for a symmetric positive semi-definite a (least squares if singular)."""
    try:
        return np.linalg.solve(a, b)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(a, b, rcond=None)[0]
