"""Bring meshes to the object frame of the thesis: meters, principal axes, origin at the COM.

Thesis 3.2.1 and 4.2.2: a reference frame from Principal Component Analysis of the mesh
vertices, the +z axis toward the side of the xy plane with more vertices, the center of mass
at the bounding-box center, and an optional rescale (Dex-Net 2.0 fits the smallest dimension
to the gripper width). Units are checked first: a mesh whose size is implausible in meters is
refused unless the caller states its scale.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import trimesh

from dexnet.constants import MAX_PLAUSIBLE_EXTENT, MIN_PLAUSIBLE_EXTENT
from dexnet.errors import ConfigError, UnitsError

__all__ = [
    "PcaWeighting",
    "RescaleRule",
    "check_units",
    "principal_axes",
    "rescale_factor",
]

PcaWeighting = Literal["vertices", "area"]
RescaleRule = Literal["none", "min_extent", "max_extent", "diagonal"]

_UNIT_GUESSES = (("millimeters", 0.001), ("centimeters", 0.01), ("inches", 0.0254))


def check_units(mesh: trimesh.Trimesh, name: str = "mesh") -> None:
    """Refuse a mesh whose size is implausible for a graspable object in meters.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Mesh already multiplied by any user-given scale.
    name : str
        File or key named in the message.

    Raises
    ------
    UnitsError
        The largest bounding-box extent is above ``MAX_PLAUSIBLE_EXTENT`` or below
        ``MIN_PLAUSIBLE_EXTENT``; the message suggests the likely unit and the scale to pass.
    """
    extent = float(mesh.extents.max())
    if MIN_PLAUSIBLE_EXTENT <= extent <= MAX_PLAUSIBLE_EXTENT:
        return
    hint = ""
    if extent > MAX_PLAUSIBLE_EXTENT:
        for unit, factor in _UNIT_GUESSES:
            if MIN_PLAUSIBLE_EXTENT * 5 <= extent * factor <= MAX_PLAUSIBLE_EXTENT / 2:
                hint = (
                    f" It looks like {unit} ({extent * factor:.3g} m across): pass "
                    f"scale={factor} (CLI: --scale {factor})."
                )
                break
    if not hint:
        hint = " Pass the factor that converts its units to meters as scale (CLI: --scale)."
    raise UnitsError(
        f"{name}: the mesh is {extent:.6g} units across its largest axis, which is not a "
        f"plausible object size in meters (expected {MIN_PLAUSIBLE_EXTENT}–"
        f"{MAX_PLAUSIBLE_EXTENT} m).{hint}"
    )


def principal_axes(mesh: trimesh.Trimesh, weighting: PcaWeighting = "vertices") -> np.ndarray:
    """Rotation whose rows are the principal axes of the mesh, decreasing variance first.

    Signs are fixed so the frame is deterministic: the x and z axes each point toward the side
    with more vertices (thesis 3.2.1; ties broken by the sign of the third moment), and
    y = z × x keeps the frame right-handed.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Any mesh with non-zero extent.
    weighting : {"vertices", "area"}
        ``"vertices"``: PCA of the vertex positions (thesis). ``"area"``: PCA of the surface
        with uniform area density, independent of the tessellation.

    Returns
    -------
    R_pca_mesh : (3, 3) float64
        Proper rotation mapping mesh-frame directions to the principal frame.

    Raises
    ------
    ConfigError
        If ``weighting`` is not ``"vertices"`` or ``"area"``.
    """
    points, weights, mean, covariance = _moments(mesh, weighting)
    eigenvalues, eigenvectors = np.linalg.eigh(covariance)
    axes = eigenvectors[:, np.argsort(eigenvalues)[::-1]].T  # rows, decreasing variance
    centered = points - mean
    x = _orient_toward_mass(axes[0], centered, weights)
    z = _orient_toward_mass(axes[2], centered, weights)
    y = np.cross(z, x)
    return np.stack([x, y / np.linalg.norm(y), z])


def rescale_factor(mesh: trimesh.Trimesh, rule: RescaleRule, target: float) -> float:
    """Scale factor that makes a bounding-box measure of ``mesh`` equal ``target``.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Mesh in meters, already in its principal frame (extents are axis-aligned).
    rule : {"none", "min_extent", "max_extent", "diagonal"}
        Which measure to set: smallest extent (Dex-Net 2.0 fits it to the gripper width),
        largest extent, or bounding-box diagonal. ``"none"`` returns 1.
    target : float
        Meters.

    Returns
    -------
    float
        Multiplier for the vertex coordinates.
    """
    if rule == "none":
        return 1.0
    extents = mesh.extents
    measure = {
        "min_extent": extents.min(),
        "max_extent": extents.max(),
        "diagonal": np.linalg.norm(extents),
    }[rule]
    return float(target / measure)


def _moments(
    mesh: trimesh.Trimesh, weighting: PcaWeighting
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Sample points, weights, mean (3,) and covariance (3, 3) for the PCA."""
    if weighting == "vertices":
        points = np.asarray(mesh.vertices, dtype=np.float64)
        weights = np.ones(len(points))
        mean = points.mean(axis=0)
        centered = points - mean
        return points, weights, mean, centered.T @ centered / len(points)
    if weighting != "area":
        raise ConfigError(f"weighting must be 'vertices' or 'area', got {weighting!r}")
    triangles = np.asarray(mesh.triangles, dtype=np.float64)
    areas = np.asarray(mesh.area_faces, dtype=np.float64)
    total = areas.sum()
    sums = triangles.sum(axis=1)  # (m, 3)
    mean = (areas[:, None] * sums / 3.0).sum(axis=0) / total
    # Uniform density on a triangle: E[x xᵀ] = (Σ v vᵀ + s sᵀ) / 12 with s = Σ v.
    second = np.einsum("mki,mkj->mij", triangles, triangles) + np.einsum("mi,mj->mij", sums, sums)
    second = (areas[:, None, None] * second / 12.0).sum(axis=0) / total
    return sums / 3.0, areas, mean, second - np.outer(mean, mean)


def _orient_toward_mass(axis: np.ndarray, centered: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Flip ``axis`` so the weighted majority of points lies on its positive side."""
    coordinate = centered @ axis
    balance = weights[coordinate > 0].sum() - weights[coordinate < 0].sum()
    if np.isclose(balance, 0.0, atol=1e-9 * weights.sum()):
        balance = float((weights * coordinate**3).sum())
    return -axis if balance < 0 else axis
