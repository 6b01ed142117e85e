"""Closing parallel jaws on a mesh: where each jaw first touches the surface (vectorized).

Each jaw starts at its open position ``center ∓ (w/2) axis`` and moves along the closing line
towards the center (jaw 1 along +axis, jaw 2 along -axis) for at most ``(w - min_width) / 2``.
The contact is the first surface point it meets. With the ``"disc"`` finger model the jaw is a
disc of the finger radius perpendicular to the axis, sampled by parallel rays; the contact is
the ray that hits first. A jaw whose open position lies inside the object (its first hit leaves
the surface) is a collision, not a contact.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from dexnet.errors import ConfigError
from dexnet.grasps import reference_approach

if TYPE_CHECKING:  # the caster (and trimesh) comes with the object, not with this module
    from dexnet.geometry.mesh_rays import MeshRayCaster

__all__ = ["ClosingResult", "FingerModel", "close_jaws", "disc_offsets"]

FingerModel = Literal["point", "disc"]

#: Reason codes in :attr:`ClosingResult.reason`.
CONTACT, MISSED, STARTS_INSIDE = 0, 1, 2
REASONS = {
    CONTACT: "contact",
    MISSED: "a jaw closed without touching the object",
    STARTS_INSIDE: "a jaw starts inside the object",
}


@dataclass(frozen=True)
class ClosingResult:
    """Contacts of closing jaws for a batch of grasps.

    Attributes
    ----------
    points : (n, 2, 3) float64
        Contact point of jaw 1 and jaw 2, meters, mesh frame (NaN where not found).
    normals : (n, 2, 3) float64
        Outward surface normals at the contacts (NaN where not found).
    directions : (n, 2, 3) float64
        Closing direction of each jaw (jaw 1: +axis, jaw 2: -axis).
    found : (n,) bool
        Both jaws touched the surface.
    reason : (n,) int
        0 contact, 1 a jaw missed, 2 a jaw starts inside the object (see ``REASONS``).
    """

    points: np.ndarray
    normals: np.ndarray
    directions: np.ndarray
    found: np.ndarray
    reason: np.ndarray


def disc_offsets(radius: float, rings: int = 2, per_ring: int = 8) -> np.ndarray:
    """Sample points of a finger disc: the center plus ``rings`` rings of ``per_ring`` points.

    Ring ``k`` (1-based) has radius ``radius * k / rings``; odd rings are rotated by half a
    step so that neighbouring rings interleave.

    Parameters
    ----------
    radius : float
        Disc (finger pad) radius, meters.
    rings : int
        Number of concentric rings around the center point.
    per_ring : int
        Points on each ring, evenly spaced in angle.

    Returns
    -------
    (1 + rings * per_ring, 2) float64
        Offsets in the disc plane, meters.
    """
    offsets = [np.zeros((1, 2))]
    for ring in range(1, rings + 1):
        r = radius * ring / rings
        angles = 2 * np.pi * (np.arange(per_ring) + 0.5 * (ring % 2)) / per_ring
        offsets.append(r * np.c_[np.cos(angles), np.sin(angles)])
    return np.vstack(offsets)


def close_jaws(
    caster: MeshRayCaster,
    centers: np.ndarray,
    axes: np.ndarray,
    open_widths: np.ndarray,
    min_width: float = 0.0,
    finger_model: FingerModel = "point",
    finger_radius: float = 0.01,
) -> ClosingResult:
    """Close the jaws of many grasps at once.

    Parameters
    ----------
    caster : MeshRayCaster
        Ray caster of the object mesh (same frame as the grasps).
    centers : (n, 3) float
        Jaw centers, meters, mesh (object) frame.
    axes : (n, 3) float
        Unit grasp axes, mesh (object) frame.
    open_widths : (n,) float
        Opening width before closing, meters.
    min_width : float
        Jaws stop at this separation, meters.
    finger_model : {"point", "disc"}
        Point fingers (one ray per jaw) or discs of ``finger_radius`` (17 rays per jaw).
    finger_radius : float
        Disc radius, meters.

    Returns
    -------
    ClosingResult

    Raises
    ------
    ConfigError
        If ``finger_model`` is not ``"point"`` or ``"disc"``.
    """
    centers = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
    axes = np.asarray(axes, dtype=np.float64).reshape(-1, 3)
    n = len(centers)
    widths = np.broadcast_to(np.asarray(open_widths, dtype=np.float64), (n,))
    travel = np.maximum(0.5 * (widths - min_width), 0.0)
    directions = np.stack([axes, -axes], axis=1)  # (n, 2, 3)
    starts = centers[:, None, :] - 0.5 * widths[:, None, None] * directions  # (n, 2, 3)
    if finger_model == "point":
        offsets = np.zeros((1, 2))
    elif finger_model == "disc":
        offsets = disc_offsets(finger_radius)
    else:
        raise ConfigError(f"finger_model must be 'point' or 'disc', got {finger_model!r}")
    u = reference_approach(axes)  # (n, 3) ⟂ axis
    v = np.cross(axes, u)
    shift = offsets[:, 0, None, None] * u[None] + offsets[:, 1, None, None] * v[None]  # (k, n, 3)
    origins = starts[None, :, :, :] + shift[:, :, None, :]  # (k, n, 2, 3)
    k = len(offsets)
    ray_dirs = np.broadcast_to(directions[None], origins.shape)
    # unlimited rays: a first hit that leaves the surface means the jaw starts inside, even
    # when that exit lies beyond the jaw's travel
    distance, _, normal = caster.first_hit(origins.reshape(-1, 3), ray_dirs.reshape(-1, 3))
    distance = distance.reshape(k, n, 2)
    normal = normal.reshape(k, n, 2, 3)
    leaving = np.einsum("knjc,njc->knj", np.nan_to_num(normal), directions) > 0
    inside = (np.isfinite(distance) & leaving).any(axis=0)  # (n, 2)
    distance = np.where(distance <= travel[None, :, None], distance, np.inf)
    best = np.argmin(distance, axis=0)  # (n, 2) first ray to touch
    d_best = np.take_along_axis(distance, best[None], axis=0)[0]
    n_best = np.take_along_axis(normal, best[None, ..., None], axis=0)[0]
    origin_best = np.take_along_axis(origins, best[None, ..., None], axis=0)[0]
    touched = np.isfinite(d_best)
    points = origin_best + np.where(touched, d_best, np.nan)[..., None] * directions
    reason = np.where(
        inside.any(axis=1), STARTS_INSIDE, np.where(touched.all(axis=1), CONTACT, MISSED)
    )
    found = reason == CONTACT
    points[~found] = np.nan
    n_best = np.where(found[:, None, None], n_best, np.nan)
    return ClosingResult(
        points=points, normals=n_best, directions=directions, found=found, reason=reason
    )
