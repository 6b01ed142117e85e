"""Soft-finger point contacts with Coulomb friction: friction cones and contact wrench bases.

Definitions follow the original Dex-Net (thesis 3.2, eq. for F_i and W) so metric values are
comparable:

- cone edges ``f_ij = n_in + μ (cos θ_j t1 + sin θ_j t2)``, θ_j = 2πj / l, j = 0..l-1, where
  ``n_in`` is the inward normal and t1 the tangent closest to the object x axis (the original
  aligns t1 with x by a 1000-step search; we take the exact maximizer), t2 = n_in × t1;
- torques ``τ = (c - z) × f`` about the center of mass z, multiplied by ``torque_scaling``;
- soft-finger torsion columns ``±π r² μ n_in · torque_scaling`` (zero force);
- every column of a contact is scaled by its normal-force magnitude
  ``max(d · n_in, 0)`` for closing direction d, and a contact whose closing direction lies
  outside its friction cone (tangential part > μ × normal part) makes the grasp invalid.
"""

from __future__ import annotations

import numpy as np

__all__ = ["friction_cone_edges", "tangent_frames", "wrench_basis"]

_PARALLEL_TOL = 1e-6  # |projection| below this: the reference axis is parallel to the normal


def tangent_frames(inward_normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tangent vectors (t1, t2) at contacts, deterministic and right-handed with the normal.

    Parameters
    ----------
    inward_normals : (..., 3) float
        Unit inward normals.

    Returns
    -------
    t1, t2 : (..., 3) float64
        t1 is the unit tangent closest to the object x axis (y axis if the normal is along x);
        t2 = n_in × t1.
    """
    n = np.asarray(inward_normals, dtype=np.float64)
    ex = np.broadcast_to([1.0, 0.0, 0.0], n.shape)
    ey = np.broadcast_to([0.0, 1.0, 0.0], n.shape)
    t1 = ex - np.sum(ex * n, axis=-1, keepdims=True) * n
    norm = np.linalg.norm(t1, axis=-1, keepdims=True)
    alt = ey - np.sum(ey * n, axis=-1, keepdims=True) * n
    t1 = np.where(norm < _PARALLEL_TOL, alt, t1)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    return t1, np.cross(n, t1)


def friction_cone_edges(
    inward_normals: np.ndarray, friction_coef: np.ndarray | float, num_facets: int = 8
) -> np.ndarray:
    """Edges of the discretized friction cone at each contact.

    Parameters
    ----------
    inward_normals : (..., 3) float
        Unit inward normals.
    friction_coef : float or (...) float
        Coulomb friction coefficient μ (broadcast against the batch shape).
    num_facets : int
        Number of cone edges l.

    Returns
    -------
    (..., l, 3) float64
        Unnormalized edges ``n_in + μ (cos θ_j t1 + sin θ_j t2)`` (unit normal component).
    """
    n = np.asarray(inward_normals, dtype=np.float64)
    mu = np.asarray(friction_coef, dtype=np.float64)[..., None, None]
    t1, t2 = tangent_frames(n)
    theta = 2.0 * np.pi * np.arange(num_facets) / num_facets
    tangents = np.cos(theta)[:, None] * t1[..., None, :] + np.sin(theta)[:, None] * t2[..., None, :]
    return n[..., None, :] + mu * tangents


def wrench_basis(
    points: np.ndarray,
    normals: np.ndarray,
    center_of_mass: np.ndarray,
    friction_coef: np.ndarray | float = 0.5,
    closing_directions: np.ndarray | None = None,
    num_cone_facets: int = 8,
    soft_fingers: bool = True,
    finger_radius: float = 0.01,
    torque_scaling: float = 1000.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Contact wrenches each contact can apply, scaled as in the original Dex-Net.

    Parameters
    ----------
    points : (..., k, 3) float
        Contact points, meters, object frame.
    normals : (..., k, 3) float
        Outward unit surface normals.
    center_of_mass : (3,) or (..., 3) float
        Meters, object frame.
    friction_coef : float or (...) float
        Friction coefficient per grasp.
    closing_directions : (..., k, 3) float, optional
        Direction each finger pushes; defaults to the inward normals (magnitude 1, valid).
    num_cone_facets : int
        Friction cone edges l per contact.
    soft_fingers : bool
        Add the two torsion columns per contact.
    finger_radius : float
        Soft-finger radius r, meters.
    torque_scaling : float
        Multiplier of the torque rows (orig 1000): the wrench norm is
        ‖f‖² + torque_scaling² ‖τ‖².

    Returns
    -------
    wrenches : (..., k, m, 6) float64
        Per contact, m = l (+2 with soft fingers) wrench columns ``(f, torque_scaling τ)``.
    valid : (...,) bool
        False where some closing direction lies outside its friction cone.
    """
    points = np.asarray(points, dtype=np.float64)
    inward = -_unit_normals(normals)
    com = np.asarray(center_of_mass, dtype=np.float64)
    mu = np.asarray(friction_coef, dtype=np.float64)
    for name, value in (("points", points), ("center_of_mass", com), ("friction_coef", mu)):
        if not np.isfinite(value).all():
            raise ValueError(f"contact {name} are not finite: {value.tolist()}")
    if np.any(mu < 0):
        raise ValueError(f"friction_coef must be non-negative, got {mu.tolist()}")
    mu_k = mu[..., None]  # per contact
    if closing_directions is None:
        magnitude = np.ones(points.shape[:-1])
        valid = np.ones(points.shape[:-2], dtype=bool)
    else:
        d = np.asarray(closing_directions, dtype=np.float64)
        d = d / np.linalg.norm(d, axis=-1, keepdims=True)
        along = np.sum(d * inward, axis=-1)
        magnitude = np.maximum(along, 0.0)
        tangential = np.linalg.norm(d - along[..., None] * inward, axis=-1)
        slips = mu_k * magnitude < tangential
        valid = ~slips.any(axis=-1)
    forces = friction_cone_edges(inward, mu_k, num_cone_facets)  # (..., k, l, 3)
    arms = points - com[..., None, :]  # (..., k, 3)
    torques = np.cross(arms[..., None, :], forces)  # (..., k, l, 3)
    columns = [np.concatenate([forces, torque_scaling * torques], axis=-1)]
    if soft_fingers:
        torsion = (np.pi * finger_radius**2 * torque_scaling) * mu_k[..., None] * inward
        zero = np.zeros_like(torsion)
        columns.append(
            np.stack(
                [np.concatenate([zero, torsion], -1), np.concatenate([zero, -torsion], -1)], axis=-2
            )
        )
    wrenches = np.concatenate(columns, axis=-2) * magnitude[..., None, None]
    return wrenches, valid


def _unit_normals(normals: np.ndarray) -> np.ndarray:
    """Normalize (..., 3) normals; raise ValueError for non-finite or zero-length ones."""
    normals = np.asarray(normals, dtype=np.float64)
    norm = np.linalg.norm(normals, axis=-1, keepdims=True)
    if not np.isfinite(norm).all() or np.any(norm < 1e-12):
        raise ValueError(f"contact normals must be finite and non-zero, got {normals.tolist()}")
    return normals / norm
