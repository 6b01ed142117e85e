"""Soft-finger point contacts with Coulomb friction: friction cones and contact wrench bases.

Definitions follow the original Dex-Net (thesis 3.2, eq. for F_i and W; code
``dexnet/grasping/contacts.py``, ``Contact3D``) so metric values are comparable:

- cone edges ``f_ij = n_in + μ (cos θ_j t1 + sin θ_j t2)``, θ_j = 2πj / l, j = 0..l-1 (no
  half-step offset), where ``n_in`` is the inward normal and (t1, t2) a tangent frame with
  t2 = n_in × t1. The frame follows one of two conventions (:data:`TANGENT_CONVENTIONS`):

  ``"original"`` (default of the friction cones)
      The original ``Contact3D.tangents(align_axes=True)``: start from the tangent basis
      (x, y) of the SVD of n_in, i.e. columns 2-3 of the Householder reflector LAPACK builds
      for n_in (y flipped if x × y points outward), then take t1 = cos θ x + sin θ y at the
      first of the 1000 angles θ_i = i 2π/1000 with the largest, strictly positive, x
      component; t1 = x when no angle has one (n_in = ±x exactly). t1 is within 0.18° of
      the tangent closest to the object x axis, but on the grid of that basis; and when
      n_in is within round-off of ±x, t1 follows the direction of the round-off.
  ``"continuous"``
      t1 is exactly the unit tangent closest to the object x axis, or the one closest to
      the y axis when the normal is within 1e-6 of ±x: continuous in the normal away from
      ±x, and insensitive to round-off there.

  The two give the same epsilon for grasps through the center of mass (the cones turn
  together about the grasp axis) and differ off it: we measured up to 1.4e-3 relative for
  face-aligned contacts whose normals carry 1e-7 of noise (docs/deviations.md);
- torques ``τ = (c - z) × f`` about the center of mass z, multiplied by ``torque_scaling``;
- soft-finger torsion columns ``±π r² μ n_in · torque_scaling`` (zero force);
- every column of a contact is scaled by its normal-force magnitude
  ``max(d · n_in, 0)`` for closing direction d, and a contact whose closing direction lies
  outside its friction cone (tangential part > μ × normal part) makes the grasp invalid.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from dexnet.contacts.model import DEFAULT_CONTACT_MODEL, ContactModel
from dexnet.errors import ConfigError, GeometryError

__all__ = ["TANGENT_CONVENTIONS", "friction_cone_edges", "tangent_frames", "wrench_basis"]

TangentConvention = Literal["original", "continuous"]

#: Names accepted by ``tangent_convention`` / ``convention`` (see the module docstring).
TANGENT_CONVENTIONS: tuple[str, ...] = ("original", "continuous")

_PARALLEL_TOL = 1e-6  # |projection| below this: the reference axis is parallel to the normal

#: Angles searched by the original alignment: θ_i = θ_(i-1) + 2π/1000 (accumulated as the
#: original loop does, so the float angles are the same).
_ALIGN_SAMPLES = 1000
_ALIGN_STEP = 2.0 * np.pi / _ALIGN_SAMPLES
_ALIGN_ANGLES = np.concatenate([[0.0], np.cumsum(np.full(_ALIGN_SAMPLES - 1, _ALIGN_STEP))])


def tangent_frames(
    inward_normals: np.ndarray, convention: TangentConvention = "continuous"
) -> tuple[np.ndarray, np.ndarray]:
    """Tangent vectors (t1, t2) at contacts, deterministic and right-handed with the normal.

    Parameters
    ----------
    inward_normals : (..., 3) float
        Unit inward normals (or any unit axis, e.g. a suction approach direction).
    convention : {"continuous", "original"}
        ``"continuous"`` (default here, used by the suction geometry): t1 is the unit tangent
        closest to the object x axis (y axis if the normal is along x). ``"original"``: the
        original Dex-Net's 1000-angle search in its SVD tangent basis (module docstring),
        the default of the friction cones.

    Returns
    -------
    t1, t2 : (..., 3) float64
        Unit tangents, t2 = n × t1.
    """
    n = np.asarray(inward_normals, dtype=np.float64)
    if convention == "original":
        return _original_tangent_frames(n)
    if convention != "continuous":
        raise ConfigError(
            f"unknown tangent convention {convention!r}; known: {', '.join(TANGENT_CONVENTIONS)}"
        )
    ex = np.broadcast_to([1.0, 0.0, 0.0], n.shape)
    ey = np.broadcast_to([0.0, 1.0, 0.0], n.shape)
    t1 = ex - np.sum(ex * n, axis=-1, keepdims=True) * n
    norm = np.linalg.norm(t1, axis=-1, keepdims=True)
    alt = ey - np.sum(ey * n, axis=-1, keepdims=True) * n
    t1 = np.where(norm < _PARALLEL_TOL, alt, t1)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    return t1, np.cross(n, t1)


def _svd_tangent_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Columns 2 and 3 of U in the SVD of each (3, 1) normal, right-handed with it.

    LAPACK's SVD of a 3 × 1 matrix (gesdd, QR path) leaves those columns equal to the
    Householder reflector H = I − τ v vᵀ that maps n to β e1 (dlarfg: β = −sign(n_x) ‖n‖,
    τ = (β − n_x) / β, v = (1, n_y / (n_x − β), n_z / (n_x − β)); H = I when n_y = n_z = 0).
    Computed here in closed form, in the same order of operations, for a batch.

    Parameters
    ----------
    n : (..., 3) float64
        Unit vectors.

    Returns
    -------
    x, y : (..., 3) float64
        Orthonormal tangents with (x × y) · n > 0.
    """
    alpha, rest = n[..., 0], n[..., 1:]
    rest_norm = np.linalg.norm(rest, axis=-1)
    reflect = rest_norm > 0
    beta = -np.copysign(np.hypot(alpha, rest_norm), alpha)
    tau = np.where(reflect, (beta - alpha) / np.where(reflect, beta, 1.0), 0.0)
    scale = 1.0 / np.where(reflect, alpha - beta, 1.0)
    v = np.concatenate([np.ones_like(alpha)[..., None], rest * scale[..., None]], axis=-1)
    x = np.array([0.0, 1.0, 0.0]) + v * (-tau * v[..., 1])[..., None]
    y = np.array([0.0, 0.0, 1.0]) + v * (-tau * v[..., 2])[..., None]
    flip = np.sum(np.cross(x, y) * n, axis=-1) < 0
    return x, np.where(flip[..., None], -y, y)


def _original_tangent_frames(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The original ``Contact3D.tangents(align_axes=True)`` frame for a batch of normals.

    The x component ``cos θ_i x_x + sin θ_i y_x`` is unimodal over the circle with its peak
    at φ = atan2(y_x, x_x), so its first maximizer on the grid is among the four grid
    angles around φ: those are evaluated with the original's float expression and ties go to
    the lowest index, as in the original's sequential strict ``>`` search.
    """
    x, y = _svd_tangent_basis(n)
    x0, y0 = x[..., 0], y[..., 0]
    phi = np.mod(np.arctan2(y0, x0), 2.0 * np.pi)
    base = np.floor(phi / _ALIGN_STEP).astype(np.int64)
    candidates = np.sort(np.mod(base[..., None] + np.arange(-1, 3), _ALIGN_SAMPLES), axis=-1)
    theta = _ALIGN_ANGLES[candidates]
    scores = np.cos(theta) * x0[..., None] + np.sin(theta) * y0[..., None]
    best = np.argmax(scores, axis=-1)
    best_theta = np.take_along_axis(theta, best[..., None], axis=-1)[..., 0]
    found = np.take_along_axis(scores, best[..., None], axis=-1)[..., 0] > 0
    best_theta = np.where(found, best_theta, 0.0)[..., None]
    t1 = np.cos(best_theta) * x + np.sin(best_theta) * y
    return t1, np.cross(n, t1)


def friction_cone_edges(
    inward_normals: np.ndarray,
    friction_coef: np.ndarray | float,
    num_facets: int = 8,
    tangent_convention: TangentConvention = "original",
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
    tangent_convention : {"original", "continuous"}
        Orientation of the pyramid about the normal (t1 of :func:`tangent_frames`).

    Returns
    -------
    (..., l, 3) float64
        Unnormalized edges ``n_in + μ (cos θ_j t1 + sin θ_j t2)`` (unit normal component).
    """
    n = np.asarray(inward_normals, dtype=np.float64)
    mu = np.asarray(friction_coef, dtype=np.float64)[..., None, None]
    t1, t2 = tangent_frames(n, tangent_convention)
    theta = 2.0 * np.pi * np.arange(num_facets) / num_facets
    tangents = np.cos(theta)[:, None] * t1[..., None, :] + np.sin(theta)[:, None] * t2[..., None, :]
    return n[..., None, :] + mu * tangents


def wrench_basis(
    points: np.ndarray,
    normals: np.ndarray,
    center_of_mass: np.ndarray,
    friction_coef: np.ndarray | float = 0.5,
    closing_directions: np.ndarray | None = None,
    contact_model: ContactModel | None = None,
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
    contact_model : ContactModel, optional
        Friction pyramid edges l, soft-finger torsion and radius r (meters), torque scaling
        (the wrench norm is ‖f‖² + torque_scaling² ‖τ‖²) and the pyramids' orientation
        (module docstring); default :data:`~dexnet.contacts.DEFAULT_CONTACT_MODEL`, the
        original Dex-Net's.

    Returns
    -------
    wrenches : (..., k, m, 6) float64
        Per contact, m = l (+2 with soft fingers) wrench columns ``(f, torque_scaling τ)``.
    valid : (...,) bool
        False where some closing direction lies outside its friction cone.
    """
    model = DEFAULT_CONTACT_MODEL if contact_model is None else contact_model
    points = np.asarray(points, dtype=np.float64)
    inward = -_unit_normals(normals)
    com = np.asarray(center_of_mass, dtype=np.float64)
    mu = np.asarray(friction_coef, dtype=np.float64)
    for name, value in (("points", points), ("center_of_mass", com), ("friction_coef", mu)):
        if not np.isfinite(value).all():
            raise GeometryError(f"contact {name} are not finite: {value.tolist()}")
    if np.any(mu < 0):
        raise ConfigError(f"friction_coef must be non-negative, got {mu.tolist()}")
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
    forces = friction_cone_edges(
        inward, mu_k, model.num_cone_facets, model.tangent_convention
    )  # (..., k, l, 3)
    arms = points - com[..., None, :]  # (..., k, 3)
    torques = np.cross(arms[..., None, :], forces)  # (..., k, l, 3)
    scaling = model.torque_scaling
    columns = [np.concatenate([forces, scaling * torques], axis=-1)]
    if model.soft_fingers:
        torsion = (np.pi * model.finger_radius**2 * scaling) * mu_k[..., None] * inward
        zero = np.zeros_like(torsion)
        columns.append(
            np.stack(
                [np.concatenate([zero, torsion], -1), np.concatenate([zero, -torsion], -1)], axis=-2
            )
        )
    wrenches = np.concatenate(columns, axis=-2) * magnitude[..., None, None]
    return wrenches, valid


def _unit_normals(normals: np.ndarray) -> np.ndarray:
    """Normalize (..., 3) normals; GeometryError for non-finite or zero-length ones."""
    normals = np.asarray(normals, dtype=np.float64)
    norm = np.linalg.norm(normals, axis=-1, keepdims=True)
    if not np.isfinite(norm).all() or np.any(norm < 1e-12):
        raise GeometryError(f"contact normals must be finite and non-zero, got {normals.tolist()}")
    return normals / norm
