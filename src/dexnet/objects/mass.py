"""Mass properties of object meshes, exact for closed surfaces and approximate otherwise.

A watertight, consistently wound mesh gets exact volume integrals (uniform density). An open
mesh has no interior, so its mass properties are those of its convex hull: the hull is closed
and contains the surface, which is the stated approximation (flagged in the result). The
center of mass is, by default, the center of the axis-aligned bounding box as in Dex-Net 2.0
(thesis 4.2.2: "a mass of 1.0 kg centered in the object bounding box since some meshes are
non-closed"); ``center_of_mass="centroid"`` uses the volume centroid instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import trimesh

from dexnet.errors import ConfigError, InvalidMeshError

__all__ = ["CenterOfMassRule", "MassProperties", "mass_properties"]

CenterOfMassRule = Literal["bbox", "centroid"]


@dataclass(frozen=True)
class MassProperties:
    """Mass properties of a rigid object with uniform density.

    Attributes
    ----------
    mass : float
        Kilograms.
    volume : float
        Cubic meters (of the convex hull when ``approximate``).
    center_of_mass : (3,) float64
        Meters, in the mesh frame.
    inertia : (3, 3) float64
        Inertia tensor about ``center_of_mass`` in kg·m², mesh-frame axes.
    approximate : bool
        True when computed from the convex hull because the mesh is not closed.
    method : str
        How the values were obtained, for reports (e.g. "exact (closed surface)").
    """

    mass: float
    volume: float
    center_of_mass: np.ndarray
    inertia: np.ndarray
    approximate: bool
    method: str


def mass_properties(
    mesh: trimesh.Trimesh,
    mass: float = 1.0,
    center_of_mass: CenterOfMassRule = "bbox",
    name: str = "mesh",
) -> MassProperties:
    """Compute mass properties for ``mesh`` with total mass ``mass``.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Surface in meters.
    mass : float
        Total mass in kilograms (> 0).
    center_of_mass : {"bbox", "centroid"}
        ``"bbox"``: center of the axis-aligned bounding box of the vertices (Dex-Net 2.0).
        ``"centroid"``: volume centroid (of the convex hull for an open mesh).
    name : str
        Used in error messages.

    Returns
    -------
    MassProperties
        Inertia is taken about the chosen center of mass (parallel-axis shift from the
        volume centroid when they differ).

    Raises
    ------
    ConfigError
        ``mass`` is not positive or ``center_of_mass`` is not ``"bbox"`` or ``"centroid"``.
    InvalidMeshError
        The solid used for integration has no positive volume (flat or degenerate mesh).
    """
    if not mass > 0:
        raise ConfigError(f"{name}: mass must be positive, got {mass}")
    with np.errstate(invalid="ignore", divide="ignore"):  # flat meshes: checked just below
        closed = bool(mesh.is_watertight and mesh.is_winding_consistent and mesh.volume > 0)
        solid = mesh if closed else mesh.convex_hull
        volume = float(solid.volume)
    if not volume > 0:
        raise InvalidMeshError(
            f"{name}: the mesh encloses no volume (it is flat or degenerate: extents "
            f"{np.round(mesh.extents, 6).tolist()} m), so it has no mass properties"
        )
    solid_props = trimesh.triangles.mass_properties(
        solid.triangles, density=mass / volume, skip_inertia=False
    )
    centroid = np.asarray(solid_props["center_mass"], dtype=np.float64)
    inertia_centroid = np.asarray(solid_props["inertia"], dtype=np.float64)
    if center_of_mass == "bbox":
        com = mesh.bounds.mean(axis=0)
    elif center_of_mass == "centroid":
        com = centroid
    else:
        raise ConfigError(f"center_of_mass must be 'bbox' or 'centroid', got {center_of_mass!r}")
    inertia = _shift_inertia(inertia_centroid, mass, com - centroid)
    method = "exact (closed surface)" if closed else "convex hull (surface is not closed)"
    return MassProperties(
        mass=float(mass),
        volume=volume,
        center_of_mass=np.asarray(com, dtype=np.float64),
        inertia=inertia,
        approximate=not closed,
        method=method,
    )


def _shift_inertia(inertia: np.ndarray, mass: float, offset: np.ndarray) -> np.ndarray:
    """Parallel-axis theorem: inertia about a point ``offset`` away from the centroid.

    Parameters
    ----------
    inertia : (3, 3) float
        About the centroid, kg·m².
    mass : float
        Kilograms.
    offset : (3,) float
        New reference point minus centroid, meters.

    Returns
    -------
    (3, 3) float
        Inertia about the new point.
    """
    d = np.asarray(offset, dtype=np.float64)
    return inertia + mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
