"""The suction-ring contact model: wrench basis and linear constraints (thesis 7.2.2, 7.7.1).

The contact frame has its origin where the approach line meets the surface and its z axis
along the approach (into the object). The contact wrench α = (f_x, f_y, f_z, τ_x, τ_y, τ_z)
is the net wrench the cup applies, f_z including the vacuum pull, subject to

    √3|f_x| ≤ μ f_N,  √3|f_y| ≤ μ f_N,  √3|τ_z| ≤ r μ f_N     (friction limit surface)
    √2|τ_x| ≤ π r κ,  √2|τ_y| ≤ π r κ                          (elastic restoring torques)
    f_z ≥ −V,  with f_N = f_z + V                              (vacuum)

The grasp map G (6×6) is the adjoint of the contact frame in the object frame about the
center of mass: forces rotate, torques rotate and gain the moment (c − z) × f.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CONSTRAINT_NAMES", "grasp_map", "ring_constraints"]

CONSTRAINT_NAMES = (
    "+fx friction",
    "-fx friction",
    "+fy friction",
    "-fy friction",
    "+tz torsion",
    "-tz torsion",
    "+tx material",
    "-tx material",
    "+ty material",
    "-ty material",
    "vacuum",
)

_S3, _S2 = np.sqrt(3.0), np.sqrt(2.0)


def ring_constraints(
    friction_coef: np.ndarray | float, radius: float, vacuum_force: float, material_limit: float
) -> tuple[np.ndarray, np.ndarray]:
    """Linear constraints ``A α ≤ b`` on the contact wrench.

    Parameters
    ----------
    friction_coef : float or (...,) float
        μ per grasp.
    radius : float
        Ring radius r, meters.
    vacuum_force : float
        V, newtons.
    material_limit : float
        κ (torque bound π r κ / √2 per tangent axis, N·m).

    Returns
    -------
    A : (..., 11, 6) float64
    b : (..., 11) float64
        Rows in the order of :data:`CONSTRAINT_NAMES`.
    """
    mu = np.asarray(friction_coef, dtype=np.float64)
    shape = mu.shape
    A = np.zeros((*shape, 11, 6))
    b = np.zeros((*shape, 11))
    r, V = radius, vacuum_force
    for row, (axis, sign, scale) in enumerate(
        ((0, 1, 1.0), (0, -1, 1.0), (1, 1, 1.0), (1, -1, 1.0), (5, 1, r), (5, -1, r))
    ):
        A[..., row, axis] = sign * _S3
        A[..., row, 2] = -scale * mu
        b[..., row] = scale * mu * V
    for row, (axis, sign) in enumerate(((3, 1), (3, -1), (4, 1), (4, -1)), start=6):
        A[..., row, axis] = sign * _S2
        b[..., row] = np.pi * r * material_limit
    A[..., 10, 2] = -1.0
    b[..., 10] = V
    return A, b


def grasp_map(frame: np.ndarray, center: np.ndarray, center_of_mass: np.ndarray) -> np.ndarray:
    """Adjoint map from contact-frame wrenches to object-frame wrenches about the COM.

    Parameters
    ----------
    frame : (..., 3, 3) float
        Contact axes as columns, object frame.
    center : (..., 3) float
        Contact origin, meters.
    center_of_mass : (..., 3) float

    Returns
    -------
    (..., 6, 6) float64
        ``[[R, 0], [[c − z]× R, R]]``.
    """
    R = np.asarray(frame, dtype=np.float64)
    arm = np.asarray(center, dtype=np.float64) - np.asarray(center_of_mass, dtype=np.float64)
    skew = np.zeros((*arm.shape[:-1], 3, 3))
    skew[..., 0, 1], skew[..., 0, 2] = -arm[..., 2], arm[..., 1]
    skew[..., 1, 0], skew[..., 1, 2] = arm[..., 2], -arm[..., 0]
    skew[..., 2, 0], skew[..., 2, 1] = -arm[..., 1], arm[..., 0]
    G = np.zeros((*R.shape[:-2], 6, 6))
    G[..., :3, :3] = R
    G[..., 3:, 3:] = R
    G[..., 3:, :3] = skew @ R
    return G
