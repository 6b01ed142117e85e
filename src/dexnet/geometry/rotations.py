"""Rotations: so(3) hat/vee, the SO(3) exponential and logarithm, quaternions, sampling.

All functions are vectorized over leading batch axes and return float64. Rotation matrices
are proper (det +1) and act on column vectors: ``p_a = R_a_b @ p_b``. Rotation vectors
(axis times angle, radians) are the so(3) coordinates ``omega``; quaternions are ordered
``(w, x, y, z)`` (scalar first), which differs from scipy's scalar-last ``as_quat()``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import GeometryError
from dexnet.geometry._validation import as_float_array
from dexnet.geometry.tolerances import SMALL_ANGLE

__all__ = [
    "hat",
    "quaternion_to_rotation",
    "random_rotation",
    "rotation_about_z",
    "rotation_from_axis_angle",
    "rotation_to_quaternion",
    "so3_exp",
    "so3_log",
    "vee",
]


def hat(omega: ArrayLike) -> NDArray[np.float64]:
    """Skew-symmetric matrix of a 3-vector, so that ``hat(a) @ b == cross(a, b)``.

    Parameters
    ----------
    omega : (..., 3) float
        Vectors (any units).

    Returns
    -------
    (..., 3, 3) float64
        Skew-symmetric matrices.
    """
    w = as_float_array(omega, "omega", (3,))
    zero = np.zeros(w.shape[:-1])
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    rows = [
        np.stack([zero, -z, y], axis=-1),
        np.stack([z, zero, -x], axis=-1),
        np.stack([-y, x, zero], axis=-1),
    ]
    return np.stack(rows, axis=-2)


def vee(matrix: ArrayLike) -> NDArray[np.float64]:
    """Inverse of :func:`hat`: the 3-vector of the skew-symmetric part of a matrix.

    Parameters
    ----------
    matrix : (..., 3, 3) float
        Matrices; only the skew-symmetric part ``(M - Mᵀ) / 2`` is used.

    Returns
    -------
    (..., 3) float64
        Vectors ``w`` with ``hat(w) == (M - Mᵀ) / 2``.
    """
    m = as_float_array(matrix, "matrix", (3, 3))
    return 0.5 * np.stack(
        [m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]],
        axis=-1,
    )


def _rodrigues_coefficients(
    theta_sq: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Return ``sin θ / θ`` and ``(1 - cos θ) / θ²`` stably, given θ² of shape (...)."""
    theta = np.sqrt(theta_sq)
    small = theta < SMALL_ANGLE
    safe = np.where(small, 1.0, theta)
    a = np.where(small, 1.0 - theta_sq / 6.0 + theta_sq**2 / 120.0, np.sin(safe) / safe)
    half_sin = np.sin(0.5 * safe) / safe
    b = np.where(small, 0.5 - theta_sq / 24.0 + theta_sq**2 / 720.0, 2.0 * half_sin**2)
    return a, b


def so3_exp(omega: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrices from rotation vectors (Rodrigues' formula).

    ``R = I + (sin θ / θ) K + ((1 - cos θ) / θ²) K²`` with ``K = hat(omega)`` and
    ``θ = |omega|``; below :data:`~dexnet.geometry.tolerances.SMALL_ANGLE` the coefficients
    are evaluated by their Taylor series, so ``omega = 0`` gives exactly the identity.

    Parameters
    ----------
    omega : (..., 3) float
        Rotation vectors: unit axis times angle, radians.

    Returns
    -------
    (..., 3, 3) float64
        Rotation matrices.
    """
    w = as_float_array(omega, "omega", (3,))
    theta_sq = np.sum(w * w, axis=-1)
    a, b = _rodrigues_coefficients(theta_sq)
    # K² = ω ωᵀ - θ² I, so R = (1 - b θ²) I + a K + b ω ωᵀ (avoids a batched matmul).
    outer = w[..., :, None] * w[..., None, :]
    diagonal = (1.0 - b * theta_sq)[..., None, None] * np.eye(3)
    return diagonal + a[..., None, None] * hat(w) + b[..., None, None] * outer


def so3_log(rotation: ArrayLike) -> NDArray[np.float64]:
    """Rotation vectors of rotation matrices (inverse of :func:`so3_exp`).

    The angle is ``atan2(|vee(R - Rᵀ)| / 2, (tr R - 1) / 2)``, accurate over all of [0, π].
    For angles up to π/2 the axis comes from the skew-symmetric part (Taylor series near 0);
    beyond π/2 it comes from the largest column of the symmetric part
    ``(R + Rᵀ)/2 - cos θ I = (1 - cos θ) n nᵀ``, with its sign taken from the skew part,
    so angles of exactly π (where ``omega`` and ``-omega`` are the same rotation; either may
    be returned) and π − 1e-9 are recovered to round-off.

    Parameters
    ----------
    rotation : (..., 3, 3) float
        Rotation matrices (assumed orthonormal with det +1; not checked).

    Returns
    -------
    (..., 3) float64
        Rotation vectors with angle ``|omega|`` in [0, π], radians.
    """
    r = as_float_array(rotation, "rotation", (3, 3))
    skew = vee(r)  # = sin θ · n
    sin_theta = np.linalg.norm(skew, axis=-1)
    cos_theta = 0.5 * (np.trace(r, axis1=-2, axis2=-1) - 1.0)
    theta = np.arctan2(sin_theta, cos_theta)

    # Small and moderate angles: omega = θ / sin θ · vee(R).
    small = theta < SMALL_ANGLE
    use_skew = cos_theta >= 0.0
    safe_sin = np.where(use_skew & ~small, sin_theta, 1.0)
    theta_sq = theta * theta
    factor = np.where(small, 1.0 + theta_sq / 6.0 + 7.0 * theta_sq**2 / 360.0, theta / safe_sin)
    omega_skew = factor[..., None] * skew

    # Large angles: axis from the symmetric part, sign from the skew part.
    symmetric = 0.5 * (r + np.swapaxes(r, -1, -2)) - cos_theta[..., None, None] * np.eye(3)
    column = np.argmax(np.diagonal(symmetric, axis1=-2, axis2=-1), axis=-1)
    axis = np.take_along_axis(symmetric, column[..., None, None], axis=-1)[..., 0]
    norm = np.linalg.norm(axis, axis=-1, keepdims=True)
    axis = axis / np.where(norm > 0.0, norm, 1.0)
    sign = np.where(np.sum(axis * skew, axis=-1) < 0.0, -1.0, 1.0)
    omega_symmetric = (sign * theta)[..., None] * axis

    return np.where(use_skew[..., None], omega_skew, omega_symmetric)


def rotation_from_axis_angle(axis: ArrayLike, angle: ArrayLike) -> NDArray[np.float64]:
    """Rotation by ``angle`` about ``axis`` (right-hand rule).

    Parameters
    ----------
    axis : (..., 3) float
        Rotation axes; normalized here, must be nonzero.
    angle : (...) float
        Angles, radians; broadcast against the batch shape of ``axis``.

    Returns
    -------
    (..., 3, 3) float64
        Rotation matrices.

    Raises
    ------
    GeometryError
        If an axis has zero length (or a shape is wrong or a value non-finite).
    """
    a = as_float_array(axis, "axis", (3,))
    theta = as_float_array(angle, "angle")
    norm = np.linalg.norm(a, axis=-1, keepdims=True)
    if np.any(norm == 0.0):
        raise GeometryError(f"axis (shape {a.shape}) has zero-length entries; axes must be nonzero")
    return so3_exp(a / norm * theta[..., None])


def rotation_about_z(theta: ArrayLike) -> NDArray[np.float64]:
    """Rotation about the +z axis by ``theta`` (counterclockwise seen from +z).

    Parameters
    ----------
    theta : (...) float
        Angles, radians.

    Returns
    -------
    (..., 3, 3) float64
        ``[[cos, -sin, 0], [sin, cos, 0], [0, 0, 1]]``.
    """
    t = as_float_array(theta, "theta")
    c, s = np.cos(t), np.sin(t)
    zero, one = np.zeros_like(t), np.ones_like(t)
    return np.stack(
        [
            np.stack([c, -s, zero], axis=-1),
            np.stack([s, c, zero], axis=-1),
            np.stack([zero, zero, one], axis=-1),
        ],
        axis=-2,
    )


def quaternion_to_rotation(quaternion: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrices from quaternions ordered ``(w, x, y, z)`` (scalar first).

    Parameters
    ----------
    quaternion : (..., 4) float
        Quaternions ``(w, x, y, z)``; normalized here, must be nonzero. ``q`` and ``-q``
        give the same rotation.

    Returns
    -------
    (..., 3, 3) float64
        Rotation matrices.

    Raises
    ------
    GeometryError
        If a quaternion has zero norm (or a shape is wrong or a value non-finite).
    """
    q = as_float_array(quaternion, "quaternion", (4,))
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm == 0.0):
        raise GeometryError(f"quaternion (shape {q.shape}) has zero-norm entries")
    w, x, y, z = np.moveaxis(q / norm, -1, 0)
    rows = [
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], axis=-1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], axis=-1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1),
    ]
    return np.stack(rows, axis=-2)


def rotation_to_quaternion(rotation: ArrayLike) -> NDArray[np.float64]:
    """Convert rotation matrices to unit quaternions ``(w, x, y, z)`` with ``w >= 0``.

    Uses the largest of ``4w², 4x², 4y², 4z²`` as the pivot (Shepperd's method), which is
    accurate for every rotation including angles near π.

    Parameters
    ----------
    rotation : (..., 3, 3) float
        Rotation matrices (assumed orthonormal with det +1; not checked).

    Returns
    -------
    (..., 4) float64
        Unit quaternions, scalar first, sign chosen so that ``w >= 0``.
    """
    r = as_float_array(rotation, "rotation", (3, 3))
    r00, r01, r02 = r[..., 0, 0], r[..., 0, 1], r[..., 0, 2]
    r10, r11, r12 = r[..., 1, 0], r[..., 1, 1], r[..., 1, 2]
    r20, r21, r22 = r[..., 2, 0], r[..., 2, 1], r[..., 2, 2]
    # Row k is 4 q_k · (w, x, y, z); pick the row with the largest 4 q_k².
    candidates = np.stack(
        [
            np.stack([1 + r00 + r11 + r22, r21 - r12, r02 - r20, r10 - r01], axis=-1),
            np.stack([r21 - r12, 1 + r00 - r11 - r22, r01 + r10, r02 + r20], axis=-1),
            np.stack([r02 - r20, r01 + r10, 1 - r00 + r11 - r22, r12 + r21], axis=-1),
            np.stack([r10 - r01, r02 + r20, r12 + r21, 1 - r00 - r11 + r22], axis=-1),
        ],
        axis=-2,
    )
    pivot = np.argmax(np.diagonal(candidates, axis1=-2, axis2=-1), axis=-1)
    q = np.take_along_axis(candidates, pivot[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., :1] < 0.0, -q, q)


def random_rotation(
    rng: np.random.Generator, size: int | tuple[int, ...] | None = None
) -> NDArray[np.float64]:
    """Rotations drawn uniformly (Haar measure) from SO(3).

    A quaternion with four independent standard-normal coordinates, normalized, is uniform
    on the unit 3-sphere, and its rotation is uniform on SO(3); the rotation angle θ then
    has density ``(1 - cos θ) / π`` on [0, π].

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness.
    size : int or tuple of int, optional
        Batch shape. None draws a single rotation.

    Returns
    -------
    (3, 3) or (*size, 3, 3) float64
        Rotation matrices.
    """
    batch = () if size is None else (size,) if np.isscalar(size) else tuple(size)
    q = rng.standard_normal((*batch, 4))
    # A zero draw has probability 0; guard anyway so the normalization never divides by 0.
    q[np.all(q == 0.0, axis=-1)] = (1.0, 0.0, 0.0, 0.0)
    return quaternion_to_rotation(q)
