"""Wrench resistance and partial closure: can the contacts resist a wrench such as gravity.

As in the original Dex-Net (``wrench_in_positive_span``): find contact-wrench coefficients
α ≥ 0 with per-finger sums ≤ the force limit that minimize ‖G α + w‖² (+ λ‖α‖²), where w is
the disturbing wrench (e.g. gravity on the object, torques × torque_scaling). The grasp resists
w when the residual is below ``wrench_norm_thresh``; wrench resistance is then
1 / (‖α‖ + ε) − 1 / (2 · force_limit), otherwise 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.contacts import DEFAULT_CONTACT_MODEL, ContactModel, wrench_basis
from dexnet.quality.qp import DEFAULT_REGULARIZER, bounded_nonnegative_least_squares

__all__ = ["ResistanceResult", "gravity_wrench", "resist_wrench", "wrench_resistance"]

#: Residual ‖Gα + w‖² below which a wrench counts as resisted (orig wrench_norm_thresh).
WRENCH_NORM_THRESH = 1e-3
#: ε of the original's 1 / (‖α‖ + ε) (finger_force_eps).
FINGER_FORCE_EPS = 1e-9
#: Standard gravity, m/s².
GRAVITY = 9.81


@dataclass(frozen=True)
class ResistanceResult:
    """Outcome of resisting one wrench.

    Attributes
    ----------
    resisted : bool
    quality : float
        Wrench resistance (0 when not resisted).
    coefficients : (m,) float64
        Optimal α over the basis columns.
    residual : float
        ‖G α + w‖² (for a wrench that is not resisted, a lower bound: the force limits are
        not applied once the unlimited residual already exceeds the threshold).
    """

    resisted: bool
    quality: float
    coefficients: np.ndarray
    residual: float


def gravity_wrench(
    mass: float, down: np.ndarray = (0.0, 0.0, -1.0), gravity: float = GRAVITY
) -> np.ndarray:
    """The wrench gravity exerts on an object about its center of mass.

    Parameters
    ----------
    mass : float
        Kilograms.
    down : (3,) float
        Direction of gravity in the object frame (normalized here).
    gravity : float
        Gravitational acceleration, m/s².

    Returns
    -------
    (6,) float64
        (force in N, zero torque).
    """
    down = np.asarray(down, dtype=np.float64)
    return np.concatenate([mass * gravity * down / np.linalg.norm(down), np.zeros(3)])


def resist_wrench(
    basis: np.ndarray,
    wrench: np.ndarray,
    groups: np.ndarray,
    force_limit: float,
    torque_scaling: float = 1000.0,
    wrench_norm_thresh: float = WRENCH_NORM_THRESH,
    regularizer: float = DEFAULT_REGULARIZER,
) -> ResistanceResult:
    """Resist ``wrench`` with non-negative combinations of the ``basis`` columns.

    Parameters
    ----------
    basis : (m, 6) float
        Contact wrench columns (torques already × torque_scaling).
    wrench : (6,) float
        Disturbing wrench (N, N·m) about the center of mass, object frame.
    groups : (m,) int
        Finger of each column; each finger's coefficients sum to at most ``force_limit``.
    force_limit : float
        Newtons per finger.
    torque_scaling : float
        Factor applied to the torque rows of ``wrench`` to match the basis (orig 1000).
    wrench_norm_thresh : float
        Residual ‖G α + w‖² below which the wrench counts as resisted.
    regularizer : float
        λ of the λ‖α‖² term (orig 1e-10).

    Returns
    -------
    ResistanceResult
    """
    target = -np.asarray(wrench, dtype=np.float64).copy()
    target[3:] *= torque_scaling
    limits = np.full(int(groups.max()) + 1, force_limit)
    alpha, residual = bounded_nonnegative_least_squares(
        basis.T, target, groups, limits, regularizer, stop_above=wrench_norm_thresh
    )
    resisted = residual < wrench_norm_thresh
    quality = 1.0 / (np.linalg.norm(alpha) + FINGER_FORCE_EPS) - 1.0 / (2 * force_limit)
    return ResistanceResult(bool(resisted), float(quality) if resisted else 0.0, alpha, residual)


def wrench_resistance(
    points: np.ndarray,
    normals: np.ndarray,
    center_of_mass: np.ndarray,
    wrench: np.ndarray,
    friction_coef: float = 0.5,
    closing_directions: np.ndarray | None = None,
    force_limit: float = 20.0,
    contact_model: ContactModel | None = None,
) -> ResistanceResult:
    """Wrench resistance of one contact set against a disturbing wrench.

    Parameters
    ----------
    points, normals : (k, 3) float
        Contact points (meters) and outward unit surface normals, object frame.
    center_of_mass : (3,) float
        Meters, object frame.
    wrench : (6,) float
        Disturbing wrench, e.g. :func:`gravity_wrench`.
    friction_coef : float
        Coulomb friction coefficient.
    closing_directions : (k, 3) float, optional
        Direction each finger pushes, object frame (default: the inward normals).
    force_limit : float
        Newtons per finger (YuMi: 20).
    contact_model : ContactModel, optional
        Friction pyramids, soft fingers, torque scaling (:class:`dexnet.contacts.ContactModel`);
        the disturbing wrench's torque is scaled the same way.

    Returns
    -------
    ResistanceResult
        Not resisted (quality 0) when a finger lies outside its friction cone.
    """
    model = DEFAULT_CONTACT_MODEL if contact_model is None else contact_model
    wrenches, valid = wrench_basis(
        points, normals, center_of_mass, friction_coef, closing_directions, model
    )
    k, m = wrenches.shape[:2]
    basis = wrenches.reshape(k * m, 6)
    groups = np.repeat(np.arange(k), m)
    if not bool(valid):
        return ResistanceResult(False, 0.0, np.zeros(k * m), float(np.sum(np.asarray(wrench) ** 2)))
    return resist_wrench(basis, wrench, groups, force_limit, model.torque_scaling)
