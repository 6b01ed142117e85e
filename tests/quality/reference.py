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


# --- the original Dex-Net contact wrenches, one contact at a time ---------------------------
# Written from the description of the original ``Contact3D.tangents`` / ``friction_cone`` /
# ``torques`` / ``normal_force_magnitude`` and ``PointGraspMetrics3D.grasp_matrix``
# (dex-net ``src/dexnet/grasping/contacts.py`` and ``quality.py``), with numpy's own SVD and
# a plain loop: independent of the closed-form, vectorized code in dexnet.contacts.


def original_tangents(inward_normal: np.ndarray, samples: int = 1000):
    """(t1, t2) as the original aligns them: SVD tangent basis, then a 1000-angle search."""
    direction = np.asarray(inward_normal, dtype=np.float64)
    u = np.linalg.svd(direction.reshape(3, 1))[0]
    x, y = u[:, 1], u[:, 2]
    if np.cross(x, y) @ direction < 0:  # right-handed with the inward normal
        y = -y
    best_theta, best_x_component, theta = 0.0, 0.0, 0.0
    for _ in range(samples):  # first angle whose tangent has the largest positive x component
        candidate = np.cos(theta) * x + np.sin(theta) * y
        if candidate[0] > best_x_component:
            best_theta, best_x_component = theta, candidate[0]
        theta += 2.0 * np.pi / samples
    t1 = np.cos(best_theta) * x + np.sin(best_theta) * y
    return t1, np.cross(direction, t1)


def original_wrenches(
    points,
    normals,
    center_of_mass,
    friction_coef,
    closing_directions,
    num_cone_faces=8,
    finger_radius=0.01,
    torque_scaling=1000.0,
):
    """Rows of the original's soft-finger grasp matrix (6, k·l + 2k), or None if a finger slips.

    Per contact: cone edges n_in + μ (cos 2πj/l t1 + sin 2πj/l t2), torques (p − com) × f,
    both scaled by the normal force max(d̂ · n_in, 0); torque rows × torque_scaling; then
    the k torsion columns +π r² μ n·n_in torque_scaling followed by the k negated ones.
    """
    forces, torques, scaled_normals = [], [], []
    for point, normal, direction in zip(points, normals, closing_directions, strict=True):
        inward = -np.asarray(normal, dtype=np.float64) / np.linalg.norm(normal)
        t1, t2 = original_tangents(inward)
        d = np.asarray(direction, dtype=np.float64) / np.linalg.norm(direction)
        magnitude = max(float(d @ inward), 0.0)
        if friction_coef * magnitude < np.hypot(d @ t1, d @ t2):
            return None  # the finger would slip
        for j in range(num_cone_faces):
            angle = 2.0 * np.pi * j / num_cone_faces
            edge = inward + friction_coef * (np.cos(angle) * t1 + np.sin(angle) * t2)
            forces.append(magnitude * edge)
            torques.append(magnitude * np.cross(np.asarray(point) - center_of_mass, edge))
        scaled_normals.append(magnitude * inward)
    grasp_matrix = np.zeros((6, len(forces) + 2 * len(scaled_normals)))
    grasp_matrix[:3, : len(forces)] = np.array(forces).T
    grasp_matrix[3:, : len(forces)] = torque_scaling * np.array(torques).T
    torsion = np.pi * finger_radius**2 * friction_coef * torque_scaling * np.array(scaled_normals).T
    k = len(scaled_normals)
    grasp_matrix[3:, -2 * k : -k] = torsion
    grasp_matrix[3:, -k:] = -torsion
    return grasp_matrix.T
