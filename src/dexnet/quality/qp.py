"""Small convex QPs of wrench analysis: min ‖A x − b‖² + λ‖x‖², x ≥ 0, group sums ≤ limits.

The regularized problem is strictly convex, so the solution is unique (the original Dex-Net
adds λ = 1e-10 for the same reason and solves with cvxopt). We solve it as a non-negative least
squares problem on the augmented system [A; √λ I] x ≈ [b; 0] (scipy's NNLS, exact active-set),
and only when that solution breaks a group limit fall back to an interior-point solve
(Clarabel) with the limits as constraints.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls

__all__ = ["bounded_nonnegative_least_squares"]

#: Regularizer λ of the original Dex-Net wrench QPs (wrench_regularizer).
DEFAULT_REGULARIZER = 1e-10


def bounded_nonnegative_least_squares(
    A: np.ndarray,
    b: np.ndarray,
    groups: np.ndarray | None = None,
    limits: np.ndarray | None = None,
    regularizer: float = DEFAULT_REGULARIZER,
    stop_above: float = np.inf,
) -> tuple[np.ndarray, float]:
    """Solve min ‖A x − b‖² + λ‖x‖² subject to x ≥ 0 and per-group sums ≤ limits.

    Parameters
    ----------
    A : (d, m) float
        Columns are basis wrenches.
    b : (d,) float
        Target wrench.
    groups : (m,) int, optional
        Group index of each column (e.g. the finger it belongs to).
    limits : (g,) float, optional
        Upper bound on the sum of x over each group.
    regularizer : float
        λ > 0.
    stop_above : float
        If the residual without the group limits is already above this, return that
        solution: the limits can only raise the residual (callers that only need to know
        whether the residual is small skip the limited solve).

    Returns
    -------
    x : (m,) float64
        The unique minimizer (of the unlimited problem when stopped early).
    residual : float
        ‖A x − b‖² (without the regularizer); a lower bound when stopped early.
    """
    A = np.asarray(A, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    m = A.shape[1]
    augmented = np.vstack([A, np.sqrt(regularizer) * np.eye(m)])
    x, _ = nnls(augmented, np.concatenate([b, np.zeros(m)]), maxiter=50 * m)
    if np.sum((A @ x - b) ** 2) > stop_above:
        return x, float(np.sum((A @ x - b) ** 2))
    if groups is not None and limits is not None:
        sums = np.bincount(groups, weights=x, minlength=len(limits))
        if np.any(sums > np.asarray(limits) * (1 + 1e-9)):
            x = _clarabel_solve(A, b, groups, np.asarray(limits, dtype=np.float64), regularizer)
    residual = float(np.sum((A @ x - b) ** 2))
    return x, residual


def _clarabel_solve(
    A: np.ndarray, b: np.ndarray, groups: np.ndarray, limits: np.ndarray, regularizer: float
) -> np.ndarray:
    """Interior-point solve of the group-limited problem (Clarabel).

    Posed as a second-order cone program, min t s.t. ‖[A; √λ I] x − [b; 0]‖ ≤ t, x ≥ 0,
    group sums ≤ limits: unlike the QP form (Hessian AᵀA + λI, condition ~1e16 for wrench
    bases) it stays well conditioned.
    """
    import clarabel
    from scipy import sparse

    d, m = A.shape
    A_aug = np.vstack([A, np.sqrt(regularizer) * np.eye(m)])
    b_aug = np.concatenate([b, np.zeros(m)])
    sums = np.zeros((len(limits), m))
    sums[groups, np.arange(m)] = 1.0
    # variables z = (x, t); cones: nonnegative (x ≥ 0, limits − sums ≥ 0), then SOC
    G = np.zeros((m + len(limits) + 1 + d + m, m + 1))
    G[:m, :m] = -np.eye(m)
    G[m : m + len(limits), :m] = sums
    G[m + len(limits), m] = -1.0
    G[m + len(limits) + 1 :, :m] = -A_aug
    h = np.concatenate([np.zeros(m), limits, [0.0], -b_aug])
    q = np.zeros(m + 1)
    q[m] = 1.0
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-12
    cones = [clarabel.NonnegativeConeT(m + len(limits)), clarabel.SecondOrderConeT(1 + d + m)]
    solver = clarabel.DefaultSolver(
        sparse.csc_matrix((m + 1, m + 1)), q, sparse.csc_matrix(G), h, cones, settings
    )
    solution = solver.solve()
    return np.maximum(np.asarray(solution.x, dtype=np.float64)[:m], 0.0)
