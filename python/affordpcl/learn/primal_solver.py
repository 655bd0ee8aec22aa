"""The MMR's one-class problem in the primal over explicit joint features
(docs/algorithms.md section 8.11): the JointSVM's solver for large n.

With joint features z_i = g(y_i) (x) phi(x_i) (g: a factor of the candidates' output Gram,
phi: Nystroem features of the input kernel), LIBSVM's one-class nu-problem, which the exact
solver hands Q to, has the primal

    min_{W, rho}  1/2 ||W||_F^2 - nu n rho + sum_i max(0, rho - g(y_i)' W phi(x_i))

(W: r x k, the one-class SVM's weight vector reshaped). Its dual variables are LIBSVM's
alpha in [0, 1] with sum alpha = nu n; the MMR solution is b = alpha / rho, C = 1 / rho.
The hinge is replaced by its quadratically smoothed form H_h (0 below 0, u^2 / 2h up to h,
u - h/2 above), whose derivative is alpha_i = clip(u_i / h, 0, 1): at the smoothed optimum
W = sum alpha_i z_i and sum alpha_i = nu n hold exactly, so alpha is a feasible dual point of
the original problem, and it tends to the exact one as h -> 0. h shrinks in stages relative
to rho (continuation), each stage solved by L-BFGS from the previous one's solution.

The objective is divided by n (same minimiser, values of order one). One evaluation is one
pass over the (n, m) float32 landmark kernel in row blocks, margins and gradient computed
while a block is in cache.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

#: Smoothing widths h / rho of the continuation stages; the last sets how close alpha is to
#: the exact dual (section 8.11 measures it).
SMOOTHING_STAGES = (0.03, 0.003)
#: Rows per block of the fused pass (about 8 MB of float32 at 1,000 landmarks).
_BLOCK_ROWS = 2048


class _Objective:
    """f(W, rho) and its gradient for one smoothing width; keeps the last alpha."""

    def __init__(self, kernel_rows, projection, row_outputs, nu):
        self.K = kernel_rows  # (n, m) float32
        self.P = projection  # (k, m)
        self.psi = row_outputs  # (n, r) float32: g of each row's label vector
        self.nu = nu
        self.n = len(kernel_rows)
        self.r = row_outputs.shape[1]
        self.k = projection.shape[0]
        self.h = 1.0
        self.alpha = np.zeros(self.n)
        self.evaluations = 0

    def split(self, theta):
        return theta[:-1].reshape(self.r, self.k), theta[-1]

    def margins(self, W) -> np.ndarray:
        A = (W @ self.P).astype(np.float32)
        out = np.empty(self.n)
        for start in range(0, self.n, _BLOCK_ROWS):
            rows = slice(start, start + _BLOCK_ROWS)
            out[rows] = np.einsum("ij,ij->i", self.K[rows] @ A.T, self.psi[rows])
        return out

    def weighted_sum(self, weights) -> np.ndarray:
        """sum_i weights_i g_i phi_i as (r, k): the W that dual weights give."""
        total = np.zeros((self.K.shape[1], self.r))
        for start in range(0, self.n, _BLOCK_ROWS):
            rows = slice(start, start + _BLOCK_ROWS)
            scaled = (weights[rows, None] * self.psi[rows]).astype(np.float32)
            total += self.K[rows].T @ scaled
        return (self.P @ total).T

    def __call__(self, theta):
        W, rho = self.split(theta)
        A = (W @ self.P).astype(np.float32)
        loss = 0.0
        gradient = np.zeros((self.K.shape[1], self.r))
        for start in range(0, self.n, _BLOCK_ROWS):
            rows = slice(start, start + _BLOCK_ROWS)
            block = self.K[rows]
            u = rho - np.einsum("ij,ij->i", block @ A.T, self.psi[rows])
            alpha = np.clip(u / self.h, 0.0, 1.0)
            loss += np.sum(np.where(u < self.h, 0.5 * alpha * u, u - 0.5 * self.h))
            self.alpha[rows] = alpha
            gradient += block.T @ (alpha[:, None] * self.psi[rows]).astype(np.float32)
        self.evaluations += 1
        n = self.n
        value = 0.5 * np.sum(W * W) / n - self.nu * rho + loss / n
        grad_W = W / n - (self.P @ gradient).T / n
        grad_rho = -self.nu + self.alpha.sum() / n
        return value, np.concatenate([grad_W.ravel(), [grad_rho]])


def solve_one_class_primal(
    kernel_rows: np.ndarray,
    projection: np.ndarray,
    row_outputs: np.ndarray,
    nu: float,
    *,
    tol: float = 1e-3,
    max_iter: int = 1000,
    start: np.ndarray | None = None,
) -> tuple[np.ndarray, float, int, np.ndarray]:
    """(alpha (n,), rho, L-BFGS iterations, solution theta = (vec W, rho)) of the smoothed one-class
    nu-problem.

    kernel_rows : (n, m) float32 kernel of the rows against the landmarks.
    projection : (k, m) Nystroem map, phi = projection @ k_L.
    row_outputs : (n, r) output features g of each row's label vector.
    tol : stopping tolerance (L-BFGS's ftol = tol 1e-4, gtol = tol 1e-3: at tol = 1e-3 the
        decision values are within a few per cent of the converged ones, far closer than
        the Nystroem approximation is to the exact kernel; section 8.11).
    start : a theta to start from (a solution for a superset of the rows, scaled by the
        fraction of rows kept: W = sum alpha_i z_i and rho grow with the rows); then only the last
        smoothing stage is solved.
    """
    objective = _Objective(
        kernel_rows, projection, np.ascontiguousarray(row_outputs, dtype=np.float32), nu
    )
    stages = SMOOTHING_STAGES
    # BLAS on one thread: the products here are skinny (r ~ 12 columns), and on this shared
    # 2-core machine two threads made a pass 1-3x slower (benchmarks/README.md, section
    # "JointSVM at scale").
    with threadpool_limits(1, "blas"):
        if start is None:
            theta = _initial_point(objective, nu)
        else:
            theta, stages = np.array(start, dtype=np.float64), stages[-1:]
        iterations = 0
        for stage in stages:
            objective.h = stage * abs(theta[-1])
            result = minimize(
                objective,
                theta,
                jac=True,
                method="L-BFGS-B",
                options={"maxiter": max_iter, "ftol": tol * 1e-4, "gtol": tol * 1e-3},
            )
            theta, iterations = result.x, iterations + int(result.nit)
        objective(theta)  # alpha of the final point
    return objective.alpha.copy(), float(theta[-1]), iterations, theta


def _initial_point(objective: _Objective, nu: float) -> np.ndarray:
    """theta of the dual point alpha = nu (feasible: sum alpha = nu n), with the rho that puts
    a fraction nu of the rows on or inside the margin."""
    W = objective.weighted_sum(np.full(objective.n, nu))
    margins = objective.margins(W)
    rho = float(np.quantile(margins, nu))
    if not rho > 0:
        rho = float(np.abs(margins).mean()) or 1.0
    return np.concatenate([W.ravel(), [rho]])
