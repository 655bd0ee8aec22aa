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

from .nystroem import BLOCK_ROWS

#: Smoothing widths h / rho of the continuation stages; the last sets how close alpha is to
#: the exact dual (section 8.11 measures it).
SMOOTHING_STAGES = (0.03, 0.003)
#: Shrinking: after the first stage only rows whose u = rho - margin lies within this
#: fraction of rho of the smoothed zone [0, h] are passed over; the others keep alpha = 0
#: or 1 and enter as a constant sum, checked after each round (about 12 % of the rows at
#: 20,000 views).
SHRINK_BAND = 0.1
_MAX_ROUNDS = 20


def _margins(kernel, psi, P, W) -> np.ndarray:
    """g_i' W phi_i of every row of a LandmarkKernel, (n,)."""
    A = (W @ P).astype(np.float32)
    out = np.empty(len(kernel))
    for rows, block in kernel.blocks():
        out[rows] = np.einsum("ij,ij->i", block @ A.T, psi[rows])
    return out


def _weighted_sum(kernel, psi, P, weights) -> np.ndarray:
    """sum_i weights_i g_i (x) phi_i as (r, k): the W that dual weights give."""
    total = np.zeros((kernel.rows.shape[1], psi.shape[1]))
    for rows, block in kernel.blocks():
        total += block.T @ (weights[rows, None] * psi[rows]).astype(np.float32)
    return (P @ total).T


class _Objective:
    """f(W, rho) / n and its gradient for one smoothing width h, over the rows in play
    (K, psi); `bounded` rows (alpha = 1) enter through their sum of joint features."""

    def __init__(self, K, psi, P, nu, n_total, h, bounded_sum=None, n_bounded=0):
        self.K, self.psi, self.P = K, psi, P
        self.nu, self.n, self.h = nu, n_total, h
        self.r, self.k = psi.shape[1], P.shape[0]
        self.bounded_sum = np.zeros((self.r, self.k)) if bounded_sum is None else bounded_sum
        self.n_bounded = n_bounded

    def split(self, theta):
        return theta[:-1].reshape(self.r, self.k), theta[-1]

    def __call__(self, theta):
        W, rho = self.split(theta)
        A = (W @ self.P).astype(np.float32)
        loss, alpha_sum = 0.0, 0.0
        gradient = np.zeros((self.K.shape[1], self.r))
        for start in range(0, len(self.K), BLOCK_ROWS):
            rows = slice(start, start + BLOCK_ROWS)
            block = self.K[rows]
            u = rho - np.einsum("ij,ij->i", block @ A.T, self.psi[rows])
            alpha = np.clip(u / self.h, 0.0, 1.0)
            loss += np.sum(np.where(u < self.h, 0.5 * alpha * u, u - 0.5 * self.h))
            alpha_sum += alpha.sum()
            gradient += block.T @ (alpha[:, None] * self.psi[rows]).astype(np.float32)
        # The bounded rows: sum (rho - margin - h/2) = n_B (rho - h/2) - <W, their sum of z>.
        loss += self.n_bounded * (rho - 0.5 * self.h) - np.sum(W * self.bounded_sum)
        n = self.n
        value = 0.5 * np.sum(W * W) / n - self.nu * rho + loss / n
        grad_W = (W - (self.P @ gradient).T - self.bounded_sum) / n
        grad_rho = -self.nu + (alpha_sum + self.n_bounded) / n
        return value, np.concatenate([grad_W.ravel(), [grad_rho]])


def solve_one_class_primal(
    kernel,
    row_outputs: np.ndarray,
    nu: float,
    *,
    tol: float = 1e-3,
    max_iter: int = 1000,
    start: np.ndarray | None = None,
) -> tuple[np.ndarray, float, int, np.ndarray]:
    """(alpha (n,), rho, L-BFGS iterations, solution theta = (vec W, rho)) of the smoothed
    one-class nu-problem.

    kernel : a LandmarkKernel: the rows' (n, m) float32 kernel against the landmarks and the
        Nystroem map P (phi = P k_L).
    row_outputs : (n, r) output features g of each row's label vector.
    tol : stopping tolerance (L-BFGS's ftol = tol 1e-4, gtol = tol 1e-3: at tol = 1e-3 the
        decision values are within a few per cent of the converged ones, far closer than
        the Nystroem approximation is to the exact kernel; section 8.11).
    start : a theta to start from (a solution for a superset of the rows, scaled by the
        fraction of rows kept: W = sum alpha_i z_i and rho grow with the rows); then only
        the last smoothing stage is solved.
    """
    K, P = kernel, kernel.projection
    psi = np.ascontiguousarray(row_outputs, dtype=np.float32)
    options = {"maxiter": max_iter, "ftol": tol * 1e-4, "gtol": tol * 1e-3}
    # BLAS on one thread: the products here are skinny (r ~ 12 columns), and on this shared
    # 2-core machine two threads made a pass 1-3x slower (section 8.11).
    with threadpool_limits(1, "blas"):
        iterations = 0
        if start is not None:
            theta = np.array(start, dtype=np.float64)
        else:
            theta = _initial_point(K, psi, P, nu)
            # The first stages, from afar, pass over every row: no partition is known yet.
            for stage in SMOOTHING_STAGES[:-1]:
                rows = K.gather()
                objective = _Objective(rows, psi, P, nu, len(K), stage * abs(theta[-1]))
                result = minimize(objective, theta, jac=True, method="L-BFGS-B", options=options)
                theta, iterations = result.x, iterations + int(result.nit)
        theta, alpha, used = _shrunk_stage(K, psi, P, nu, theta, SMOOTHING_STAGES[-1], options)
    return alpha, float(theta[-1]), iterations + used, theta


def _shrunk_stage(K, psi, P, nu, theta, stage, options):
    """One smoothing stage by rounds of L-BFGS over the rows near the smoothed zone, the
    others fixed at alpha = 0 or 1, until no fixed row is on the wrong side at the
    solution. Returns (theta, alpha of every row at it, iterations).

    Fixed rows enter linearly, so a round's objective can run away (rho -> -inf when more
    rows are fixed at alpha = 1 than nu n allow); a round is kept only if it lowers the true
    objective (computed from the check pass's margins), else the band is widened, up to every
    row: the last resort is the unshrunk problem."""
    k = P.shape[0]
    h = stage * abs(theta[-1])
    u = theta[-1] - _margins(K, psi, P, theta[:-1].reshape(-1, k))
    value = _true_value(theta, u, h, nu, k)
    width, iterations = SHRINK_BAND, 0
    for _ in range(_MAX_ROUNDS):
        band = width * abs(theta[-1])
        active = (u > -band) & (u < h + band)
        bounded = u >= h + band
        objective = _Objective(
            K.gather(active),
            psi[active],
            P,
            nu,
            len(K),
            h,
            bounded_sum=_weighted_sum(K, psi, P, bounded.astype(np.float64)),
            n_bounded=int(bounded.sum()),
        )
        result = minimize(objective, theta, jac=True, method="L-BFGS-B", options=options)
        iterations += int(result.nit)
        new_u = result.x[-1] - _margins(K, psi, P, result.x[:-1].reshape(-1, k))
        new_value = _true_value(result.x, new_u, h, nu, k)
        if not new_value <= value + 1e-12 * abs(value):
            width *= 4  # this partition was too far off: more rows in play
            continue
        theta, u, value = result.x, new_u, new_value
        wrong = (bounded & (u < h)) | (~active & ~bounded & (u > 0))
        if not wrong.any():
            break
    return theta, np.clip(u / h, 0.0, 1.0), iterations


def _true_value(theta, u, h, nu, k) -> float:
    """The stage's objective over every row, from their u = rho - margin."""
    W = theta[:-1]
    loss = np.where(u <= 0, 0.0, np.where(u < h, u * u / (2 * h), u - 0.5 * h)).sum()
    return float((0.5 * W @ W + loss) / len(u) - nu * theta[-1])


def _initial_point(K, psi, P, nu) -> np.ndarray:
    """theta of the dual point alpha = nu (feasible: sum alpha = nu n), with the rho that puts
    a fraction nu of the rows on or inside the margin."""
    W = _weighted_sum(K, psi, P, np.full(len(K), nu))
    margins = _margins(K, psi, P, W)
    rho = float(np.quantile(margins, nu))
    if not rho > 0:
        rho = float(np.abs(margins).mean()) or 1.0
    return np.concatenate([W.ravel(), [rho]])
