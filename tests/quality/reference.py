"""Independent reference implementations for the quality tests (slow, obvious, different solvers).

The Ferrari-Canny reference follows the original Dex-Net algorithm: qhull with its default
options for the facets, then one min-norm QP per facet solved with cvxopt.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull


def _cvxopt_min_norm_in_simplex(vertices: np.ndarray) -> float:
    """min ‖Vᵀ α‖ over α ≥ 0, Σα = 1 (vertices: rows), solved with cvxopt."""
    import cvxopt

    cvxopt.solvers.options["show_progress"] = False
    cvxopt.solvers.options["abstol"] = 1e-12
    cvxopt.solvers.options["reltol"] = 1e-12
    cvxopt.solvers.options["feastol"] = 1e-12
    k = len(vertices)
    P = cvxopt.matrix(2.0 * vertices @ vertices.T + 1e-14 * np.eye(k))
    q = cvxopt.matrix(np.zeros(k))
    G = cvxopt.matrix(-np.eye(k))
    h = cvxopt.matrix(np.zeros(k))
    A = cvxopt.matrix(np.ones((1, k)))
    b = cvxopt.matrix(np.ones(1))
    x = np.array(cvxopt.solvers.qp(P, q, G, h, A, b)["x"]).ravel()
    return float(np.linalg.norm(vertices.T @ x))


def reference_epsilon(wrenches: np.ndarray) -> float:
    """Ferrari-Canny epsilon of a wrench set (rows) by per-facet QPs; 0 if origin outside."""
    hull = ConvexHull(wrenches)
    if np.any(hull.equations[:, -1] > 0):  # origin violates some facet: outside
        return 0.0
    return min(_cvxopt_min_norm_in_simplex(wrenches[s]) for s in hull.simplices)


def cvxopt_bounded_nnls(A, b, groups, limits, regularizer=1e-10):
    """min ‖A x − b‖² + λ‖x‖², x ≥ 0, group sums ≤ limits, solved with cvxopt."""
    import cvxopt

    cvxopt.solvers.options["show_progress"] = False
    for key in ("abstol", "reltol", "feastol"):
        cvxopt.solvers.options[key] = 1e-13
    m = A.shape[1]
    P = cvxopt.matrix(2.0 * (A.T @ A + regularizer * np.eye(m)))
    q = cvxopt.matrix(-2.0 * A.T @ b)
    sums = np.zeros((len(limits), m))
    sums[groups, np.arange(m)] = 1.0
    G = cvxopt.matrix(np.vstack([-np.eye(m), sums]))
    h = cvxopt.matrix(np.concatenate([np.zeros(m), limits]))
    return np.array(cvxopt.solvers.qp(P, q, G, h)["x"]).ravel()
