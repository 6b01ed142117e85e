"""Rigid transforms as 4×4 homogeneous float64 matrices, batched over leading axes.

A transform ``T_a_b`` maps coordinates in frame ``b`` to coordinates in frame ``a``:
``p_a = R_a_b p_b + t_a_b``, with ``R_a_b = T_a_b[..., :3, :3]`` and
``t_a_b = T_a_b[..., :3, 3]`` (the origin of ``b`` expressed in ``a``). Batches put the
batch axes first: ``(N, 4, 4)`` transforms, ``(N, k, 3)`` point sets. Batch axes broadcast
as in numpy.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import GeometryError
from dexnet.geometry._validation import as_float_array
from dexnet.geometry.tolerances import RIGID_TOL

__all__ = [
    "compose",
    "invert_transform",
    "is_rigid_transform",
    "make_transform",
    "transform_points",
    "transform_vectors",
]


def make_transform(rotation: ArrayLike, translation: ArrayLike) -> NDArray[np.float64]:
    """Assemble homogeneous transforms from rotations and translations.

    Parameters
    ----------
    rotation : (..., 3, 3) float
        Rotation matrices ``R_a_b`` (not checked for orthonormality; see
        :func:`is_rigid_transform`).
    translation : (..., 3) float
        Translations ``t_a_b``, meters. Batch shapes of both arguments broadcast.

    Returns
    -------
    (..., 4, 4) float64
        ``T_a_b = [[R, t], [0, 0, 0, 1]]``.
    """
    r = as_float_array(rotation, "rotation", (3, 3))
    t = as_float_array(translation, "translation", (3,))
    batch = np.broadcast_shapes(r.shape[:-2], t.shape[:-1])
    transform = np.zeros((*batch, 4, 4))
    transform[..., :3, :3] = r
    transform[..., :3, 3] = t
    transform[..., 3, 3] = 1.0
    return transform


def invert_transform(transform: ArrayLike) -> NDArray[np.float64]:
    """Invert rigid transforms in closed form: ``T_b_a = [[Rᵀ, -Rᵀ t], [0, 1]]``.

    Parameters
    ----------
    transform : (..., 4, 4) float
        Rigid transforms ``T_a_b`` (rigidity assumed, not checked).

    Returns
    -------
    (..., 4, 4) float64
        Inverses ``T_b_a``.
    """
    t = as_float_array(transform, "transform", (4, 4))
    rotation_t = np.swapaxes(t[..., :3, :3], -1, -2)
    translation = -(rotation_t @ t[..., :3, 3:4])[..., 0]
    return make_transform(rotation_t, translation)


def compose(*transforms: ArrayLike) -> NDArray[np.float64]:
    """Compose transforms left to right: ``compose(T_a_b, T_b_c) == T_a_c``.

    Parameters
    ----------
    *transforms : (..., 4, 4) float
        One or more transforms whose batch shapes broadcast together.

    Returns
    -------
    (..., 4, 4) float64
        The matrix product ``T_1 @ T_2 @ ... @ T_n``.

    Raises
    ------
    GeometryError
        If no transform is given, or one has the wrong shape.
    """
    if not transforms:
        raise GeometryError("compose needs at least one transform")
    result = as_float_array(transforms[0], "transforms[0]", (4, 4))
    for index, transform in enumerate(transforms[1:], start=1):
        result = result @ as_float_array(transform, f"transforms[{index}]", (4, 4))
    return result


def _apply(
    matrices: NDArray[np.float64],
    offsets: NDArray[np.float64] | None,
    vectors: ArrayLike,
    name: str,
) -> NDArray[np.float64]:
    """Apply ``R v + t`` to (..., k, 3) or (3,) vectors with broadcasting batch axes."""
    v = as_float_array(vectors, name, (3,))
    single = v.ndim == 1
    if single:
        v = v[None, :]
    result = v @ np.swapaxes(matrices, -1, -2)
    if offsets is not None:
        result = result + offsets[..., None, :]
    return result[..., 0, :] if single else result


def transform_points(transform: ArrayLike, points: ArrayLike) -> NDArray[np.float64]:
    """Map points from frame ``b`` to frame ``a``: ``p_a = R_a_b p_b + t_a_b``.

    Parameters
    ----------
    transform : (..., 4, 4) float
        Transforms ``T_a_b``.
    points : (..., k, 3) or (3,) float
        Points in frame ``b``, meters. A ``(k, 3)`` set is mapped by every transform of a
        batch; ``(N, k, 3)`` with ``(N, 4, 4)`` pairs them up (batch axes broadcast).

    Returns
    -------
    (..., k, 3) or (..., 3) float64
        Points in frame ``a``, meters; a single ``(3,)`` point gives ``(..., 3)``.
    """
    t = as_float_array(transform, "transform", (4, 4))
    return _apply(t[..., :3, :3], t[..., :3, 3], points, "points")


def transform_vectors(transform: ArrayLike, vectors: ArrayLike) -> NDArray[np.float64]:
    """Rotate free vectors (directions, normals) from frame ``b`` to frame ``a``.

    Only the rotation applies: ``v_a = R_a_b v_b``.

    Parameters
    ----------
    transform : (..., 4, 4) float
        Transforms ``T_a_b``.
    vectors : (..., k, 3) or (3,) float
        Vectors in frame ``b`` (any units); broadcasting as in :func:`transform_points`.

    Returns
    -------
    (..., k, 3) or (..., 3) float64
        Vectors in frame ``a``.
    """
    t = as_float_array(transform, "transform", (4, 4))
    return _apply(t[..., :3, :3], None, vectors, "vectors")


def is_rigid_transform(transform: ArrayLike, tol: float = RIGID_TOL) -> NDArray[np.bool_]:
    """Whether each matrix is a proper rigid transform.

    True when ``max |RᵀR - I| <= tol``, ``|det R - 1| <= tol``, the bottom row is
    ``(0, 0, 0, 1)`` within ``tol`` and every entry is finite.

    Parameters
    ----------
    transform : (..., 4, 4) float
        Candidate transforms; non-finite entries give False instead of raising.
    tol : float
        Absolute tolerance, default :data:`~dexnet.geometry.tolerances.RIGID_TOL`.

    Returns
    -------
    (...) bool ndarray
        One flag per matrix (a 0-d array for a single matrix; use ``bool()`` on it).
    """
    t = as_float_array(transform, "transform", (4, 4), finite=False)
    finite = np.all(np.isfinite(t), axis=(-2, -1))
    t = np.where(finite[..., None, None], t, 0.0)
    r = t[..., :3, :3]
    orthogonal = np.max(np.abs(np.swapaxes(r, -1, -2) @ r - np.eye(3)), axis=(-2, -1)) <= tol
    proper = np.abs(np.linalg.det(r) - 1.0) <= tol
    bottom = np.max(np.abs(t[..., 3, :] - (0.0, 0.0, 0.0, 1.0)), axis=-1) <= tol
    return np.asarray(finite & orthogonal & proper & bottom)
