"""Ferrari-Canny L1 (epsilon) quality and force closure of point-contact grasps.

epsilon is the radius of the largest origin-centered ball inside the convex hull of the
contact wrenches (thesis 2.3, [41]); it is 0 when the origin is not strictly inside, i.e. when
the grasp is not in force closure. Wrenches are built by :func:`dexnet.contacts.wrench_basis`
with the original Dex-Net's scaling, so values are comparable with its labels (Dex-Net 2.0
positive: robust epsilon > 0.002).
"""

from __future__ import annotations

import numpy as np

from dexnet.contacts import ContactModel, wrench_basis
from dexnet.quality.hull import origin_depth_in_hull

__all__ = ["epsilon_from_wrenches", "ferrari_canny", "force_closure"]

#: Depth (wrench units) below which the origin counts as on the boundary: far below the
#: 0.002 label threshold and far above round-off on unit-scale wrenches.
FORCE_CLOSURE_TOL = 1e-9


def epsilon_from_wrenches(wrenches: np.ndarray, valid: np.ndarray | None = None) -> np.ndarray:
    """Ferrari-Canny epsilon of batches of wrench sets.

    Parameters
    ----------
    wrenches : (..., m, 6) float
        Wrench sets, one per grasp.
    valid : (...,) bool, optional
        Grasps marked invalid (e.g. a finger outside its friction cone) get 0.

    Returns
    -------
    (...,) float64
        epsilon ≥ 0; 0 where the origin is outside, on the boundary or the hull is flat.
    """
    wrenches = np.asarray(wrenches, dtype=np.float64)
    batch = wrenches.shape[:-2]
    flat = wrenches.reshape(-1, *wrenches.shape[-2:])
    ok = np.ones(len(flat), bool) if valid is None else np.broadcast_to(valid, batch).reshape(-1)
    depth = np.array(
        [origin_depth_in_hull(w) if keep else 0.0 for w, keep in zip(flat, ok, strict=True)]
    )
    return np.where(depth > FORCE_CLOSURE_TOL, depth, 0.0).reshape(batch)


def ferrari_canny(
    points: np.ndarray,
    normals: np.ndarray,
    center_of_mass: np.ndarray,
    friction_coef: np.ndarray | float = 0.5,
    closing_directions: np.ndarray | None = None,
    contact_model: ContactModel | None = None,
) -> float | np.ndarray:
    """Ferrari-Canny L1 epsilon quality of contact sets.

    Parameters
    ----------
    points : (k, 3) or (N, k, 3) float
        Contact points, meters, object frame.
    normals : (k, 3) or (N, k, 3) float
        Outward unit surface normals at the contacts, object frame.
    center_of_mass : (3,) or (N, 3) float
        Meters, object frame.
    friction_coef : float or (N,) float
        Coulomb friction coefficient.
    closing_directions : same shape as points, optional
        Direction each finger pushes (a parallel jaw: ±axis), object frame. Default: the
        inward normals.
    contact_model : ContactModel, optional
        Friction pyramids, soft fingers, torque scaling (:class:`dexnet.contacts.ContactModel`);
        default the original Dex-Net's.

    Returns
    -------
    float or (N,) float64
        epsilon ≥ 0 in wrench units (force N-equivalents with torques × torque_scaling).
    """
    wrenches, valid = wrench_basis(
        points, normals, center_of_mass, friction_coef, closing_directions, contact_model
    )
    merged = wrenches.reshape(*wrenches.shape[:-3], -1, 6)
    eps = epsilon_from_wrenches(merged, valid)
    return float(eps) if eps.ndim == 0 else eps


def force_closure(
    points: np.ndarray,
    normals: np.ndarray,
    center_of_mass: np.ndarray,
    friction_coef: np.ndarray | float = 0.5,
    closing_directions: np.ndarray | None = None,
    contact_model: ContactModel | None = None,
) -> bool | np.ndarray:
    """Whether the origin lies strictly inside the contact wrench hull (force closure).

    Parameters
    ----------
    points : (k, 3) or (N, k, 3) float
        Contact points, meters, object frame.
    normals : (k, 3) or (N, k, 3) float
        Outward unit surface normals at the contacts, object frame.
    center_of_mass : (3,) or (N, 3) float
        Meters, object frame.
    friction_coef : float or (N,) float
        Coulomb friction coefficient.
    closing_directions : same shape as points, optional
        Direction each finger pushes, object frame. Default: the inward normals.
    contact_model : ContactModel, optional
        As :func:`ferrari_canny`.

    Returns
    -------
    bool or (N,) bool
        Ferrari-Canny epsilon > 0.
    """
    eps = np.asarray(
        ferrari_canny(
            points, normals, center_of_mass, friction_coef, closing_directions, contact_model
        )
    )
    closed = eps > 0
    return bool(closed) if closed.ndim == 0 else closed
