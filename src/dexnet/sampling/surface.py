"""Uniform random points on a triangle mesh's surface, with their face normals."""

from __future__ import annotations

import numpy as np
import trimesh

from dexnet.errors import ConfigError, InvalidMeshError

__all__ = ["sample_surface"]


def sample_surface(
    mesh: trimesh.Trimesh, n: int, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sample points uniformly by area on a mesh's surface.

    A face is drawn with probability proportional to its area, then a point uniformly inside
    it from two uniform barycentric coordinates (reflected into the triangle when their sum
    exceeds one).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Surface, meters, any frame (the outputs are in the same frame).
    n : int
        Number of points (≥ 0).
    rng : numpy.random.Generator
        Source of randomness; the same state gives the same points.

    Returns
    -------
    points : (n, 3) float64
        Surface points, meters.
    normals : (n, 3) float64
        Outward unit face normals at the points.
    faces : (n,) int64
        Index of the face each point lies on.

    Raises
    ------
    InvalidMeshError
        The mesh has no faces of positive area.
    ConfigError
        ``n`` is negative.
    """
    if n < 0:
        raise ConfigError(f"number of surface samples must be non-negative, got {n}")
    areas = np.asarray(mesh.area_faces, dtype=np.float64)
    total = areas.sum() if len(areas) else 0.0
    if not (np.isfinite(total) and total > 0):
        raise InvalidMeshError(
            f"cannot sample the surface of a mesh with {len(areas)} faces and area {total:g} m²"
        )
    faces = rng.choice(len(areas), size=n, p=areas / total).astype(np.int64)
    uv = rng.random((n, 2))
    flip = uv.sum(axis=1) > 1.0
    uv[flip] = 1.0 - uv[flip]
    triangles = np.asarray(mesh.triangles, dtype=np.float64)[faces]  # (n, 3, 3)
    points = (
        triangles[:, 0]
        + uv[:, :1] * (triangles[:, 1] - triangles[:, 0])
        + uv[:, 1:] * (triangles[:, 2] - triangles[:, 0])
    )
    normals = np.asarray(mesh.face_normals, dtype=np.float64)[faces]
    return points, normals, faces
