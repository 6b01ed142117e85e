"""The se(3) exponential and logarithm, and Gaussian perturbation of rigid transforms.

Twists are ordered **translation first**: ``xi = (v, omega)`` with ``v = xi[..., :3]``
(meters) and ``omega = xi[..., 3:]`` (rotation vector, radians). ``se3_exp(xi)`` is the
transform ``[[exp(hat(omega)), V(omega) v], [0, 1]]`` where ``V`` is the left Jacobian of
SO(3); ``se3_log`` inverts it for rotation angles in [0, π].
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import GeometryError
from dexnet.geometry._validation import as_float_array, as_nonnegative_scalar
from dexnet.geometry.rotations import hat, so3_exp, so3_log
from dexnet.geometry.tolerances import SMALL_ANGLE
from dexnet.geometry.transforms import compose, make_transform

__all__ = ["perturb_transform", "se3_exp", "se3_log"]


def _left_jacobian(omega: NDArray[np.float64]) -> NDArray[np.float64]:
    """``V = I + ((1 - cos θ)/θ²) K + ((θ - sin θ)/θ³) K²`` for (..., 3) ``omega``."""
    theta_sq = np.sum(omega * omega, axis=-1)
    theta = np.sqrt(theta_sq)
    small = theta < SMALL_ANGLE
    safe = np.where(small, 1.0, theta)
    b = np.where(
        small, 0.5 - theta_sq / 24.0 + theta_sq**2 / 720.0, 2.0 * (np.sin(0.5 * safe) / safe) ** 2
    )
    c = np.where(
        small,
        1.0 / 6.0 - theta_sq / 120.0 + theta_sq**2 / 5040.0,
        (safe - np.sin(safe)) / safe**3,
    )
    outer = omega[..., :, None] * omega[..., None, :]  # K² = ω ωᵀ - θ² I
    diagonal = (1.0 - c * theta_sq)[..., None, None] * np.eye(3)
    return diagonal + b[..., None, None] * hat(omega) + c[..., None, None] * outer


def _left_jacobian_inverse(omega: NDArray[np.float64]) -> NDArray[np.float64]:
    """``V⁻¹ = I - K/2 + ((1 - (θ/2) cot(θ/2)) / θ²) K²`` for (..., 3) ``omega``, θ <= π."""
    theta_sq = np.sum(omega * omega, axis=-1)
    theta = np.sqrt(theta_sq)
    small = theta < SMALL_ANGLE
    safe = np.where(small, 1.0, theta)
    half = 0.5 * safe
    d = np.where(
        small,
        1.0 / 12.0 + theta_sq / 720.0 + theta_sq**2 / 30240.0,
        (1.0 - half * np.cos(half) / np.sin(half)) / safe**2,
    )
    outer = omega[..., :, None] * omega[..., None, :]  # K² = ω ωᵀ - θ² I
    diagonal = (1.0 - d * theta_sq)[..., None, None] * np.eye(3)
    return diagonal - 0.5 * hat(omega) + d[..., None, None] * outer


def se3_exp(xi: ArrayLike) -> NDArray[np.float64]:
    """Rigid transforms from twists ``xi = (v, omega)`` (translation first).

    Parameters
    ----------
    xi : (..., 6) float
        Twists: ``xi[..., :3]`` translational part ``v`` (meters), ``xi[..., 3:]`` rotation
        vector ``omega`` (radians). Taylor series are used for angles below
        :data:`~dexnet.geometry.tolerances.SMALL_ANGLE`.

    Returns
    -------
    (..., 4, 4) float64
        ``[[so3_exp(omega), V(omega) v], [0, 0, 0, 1]]``.
    """
    x = as_float_array(xi, "xi", (6,))
    v, omega = x[..., :3], x[..., 3:]
    translation = (_left_jacobian(omega) @ v[..., None])[..., 0]
    return make_transform(so3_exp(omega), translation)


def se3_log(transform: ArrayLike) -> NDArray[np.float64]:
    """Twists ``xi = (v, omega)`` of rigid transforms (inverse of :func:`se3_exp`).

    Parameters
    ----------
    transform : (..., 4, 4) float
        Rigid transforms (rigidity assumed, not checked).

    Returns
    -------
    (..., 6) float64
        Twists, translation first; the rotation angle ``|omega|`` lies in [0, π]. At an angle
        of exactly π either of the two equivalent twists may be returned.
    """
    t = as_float_array(transform, "transform", (4, 4))
    omega = so3_log(t[..., :3, :3])
    v = (_left_jacobian_inverse(omega) @ t[..., :3, 3:4])[..., 0]
    return np.concatenate([v, omega], axis=-1)


def perturb_transform(
    transform: ArrayLike,
    rng: np.random.Generator,
    sigma_translation: float,
    sigma_rotation: float,
    size: int | tuple[int, ...] | None = None,
) -> NDArray[np.float64]:
    """Gaussian right perturbations ``T' = T ∘ se3_exp(xi)`` of rigid transforms.

    ``xi = (v, omega) ~ N(0, diag(σ_t² I₃, σ_r² I₃))``. The perturbation is applied on the
    right, i.e. in the local frame of ``T``: for ``T = T_world_grasp`` the noise is expressed
    in grasp coordinates, and ``se3_log(invert_transform(T) @ T')`` recovers ``xi``.

    Parameters
    ----------
    transform : (..., 4, 4) float
        Nominal rigid transforms ``T_a_b``.
    rng : numpy.random.Generator
        Source of randomness.
    sigma_translation : float
        Standard deviation σ_t of each translational twist coordinate, meters.
    sigma_rotation : float
        Standard deviation σ_r of each rotation-vector coordinate, radians.
    size : int or tuple of int, optional
        Batch shape of the output, as in ``numpy.random.Generator.normal``: the batch shape
        of ``transform`` must broadcast to it. None uses the batch shape of ``transform``.
        For ``S`` samples of each of ``N`` transforms pass ``transform[:, None]`` with
        ``size=(N, S)``; for ``S`` samples of a single (4, 4) transform pass ``size=S``.

    Returns
    -------
    (*size, 4, 4) float64
        Perturbed transforms ``T'_a_b``.

    Raises
    ------
    ConfigError
        If a sigma is negative or non-finite.
    GeometryError
        If ``transform`` is malformed or its batch shape does not broadcast to ``size``.
    """
    t = as_float_array(transform, "transform", (4, 4))
    sigma_t = as_nonnegative_scalar(sigma_translation, "sigma_translation")
    sigma_r = as_nonnegative_scalar(sigma_rotation, "sigma_rotation")
    if size is None:
        batch = t.shape[:-2]
    else:
        batch = (size,) if np.isscalar(size) else tuple(size)
        try:
            np.broadcast_shapes(t.shape[:-2], batch)
        except ValueError as error:
            raise GeometryError(
                f"transform batch shape {t.shape[:-2]} does not broadcast to size {batch}"
            ) from error
        if np.broadcast_shapes(t.shape[:-2], batch) != batch:
            raise GeometryError(f"transform batch shape {t.shape[:-2]} is larger than size {batch}")
    xi = rng.standard_normal((*batch, 6)) * np.array([sigma_t] * 3 + [sigma_r] * 3)
    return compose(t, se3_exp(xi))
