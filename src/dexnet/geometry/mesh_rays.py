"""Exact first-hit ray casting on triangle meshes: Embree finds the triangle, float64 the point.

Embree (through trimesh/embreex) works in float32, so its hit points are off by ~1e-7 relative.
We use it only to find which triangle a ray hits first, then intersect that triangle exactly in
float64 (Möller-Trumbore), so contact points and distances are exact to round-off.
"""

from __future__ import annotations

import weakref

import numpy as np
import trimesh

__all__ = ["MeshRayCaster", "caster_for"]

_CASTERS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def caster_for(obj) -> MeshRayCaster:
    """The ray caster of ``obj.mesh``, built once per object and reused.

    Parameters
    ----------
    obj : GraspableObject
        Any object with a ``.mesh``; it must not be mutated afterwards (objects are frozen).
    """
    caster = _CASTERS.get(obj)
    if caster is None:
        caster = MeshRayCaster(obj.mesh)
        _CASTERS[obj] = caster
    return caster


class MeshRayCaster:
    """First-hit ray queries against one mesh (built once, queried many times).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Triangle mesh, meters, in the frame the rays are given in.
    """

    def __init__(self, mesh: trimesh.Trimesh):
        self.mesh = mesh
        self._triangles = np.asarray(mesh.triangles, dtype=np.float64)
        self._normals = np.asarray(mesh.face_normals, dtype=np.float64)
        if trimesh.ray.has_embree:
            from trimesh.ray.ray_pyembree import RayMeshIntersector
        else:  # pragma: no cover - embreex is a dependency; the fallback is slow but exact
            from trimesh.ray.ray_triangle import RayMeshIntersector
        self._intersector = RayMeshIntersector(mesh)

    def first_hit(
        self, origins: np.ndarray, directions: np.ndarray, max_distance: np.ndarray | float = np.inf
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Nearest intersection of each ray with the mesh.

        Parameters
        ----------
        origins : (n, 3) float
            Ray origins, meters.
        directions : (n, 3) float
            Unit ray directions.
        max_distance : float or (n,) float
            Hits farther than this (meters along the ray) count as misses.

        Returns
        -------
        distance : (n,) float64
            Distance along the ray to the hit, ``inf`` for misses.
        face : (n,) int64
            Index of the triangle hit, -1 for misses.
        normal : (n, 3) float64
            Outward unit normal of the triangle hit (NaN for misses).
        """
        origins = np.asarray(origins, dtype=np.float64).reshape(-1, 3)
        directions = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        n = len(origins)
        distance = np.full(n, np.inf)
        face = np.full(n, -1, dtype=np.int64)
        normal = np.full((n, 3), np.nan)
        if n == 0:
            return distance, face, normal
        hit = np.asarray(self._intersector.intersects_first(origins, directions), dtype=np.int64)
        ok = hit >= 0
        if ok.any():
            t = _ray_triangle_distance(origins[ok], directions[ok], self._triangles[hit[ok]])
            distance[ok] = t
            face[ok] = hit[ok]
        limit = np.broadcast_to(np.asarray(max_distance, dtype=np.float64), (n,))
        miss = ~np.isfinite(distance) | (distance > limit)
        distance[miss] = np.inf
        face[miss] = -1
        good = face >= 0
        normal[good] = self._normals[face[good]]
        return distance, face, normal


def _ray_triangle_distance(
    origins: np.ndarray, directions: np.ndarray, triangles: np.ndarray
) -> np.ndarray:
    """Distance along each ray to the plane of its triangle (Möller-Trumbore, float64).

    Parameters
    ----------
    origins, directions : (n, 3) float
    triangles : (n, 3, 3) float

    Returns
    -------
    (n,) float64
        Signed distance ``t`` with ``origin + t * direction`` on the triangle's plane; the
        triangle is known to be hit, so only the plane intersection is needed. ``inf`` where
        the ray is parallel to the plane.
    """
    e1 = triangles[:, 1] - triangles[:, 0]
    e2 = triangles[:, 2] - triangles[:, 0]
    p = np.cross(directions, e2)
    det = np.einsum("ij,ij->i", e1, p)
    s = origins - triangles[:, 0]
    q = np.cross(s, e1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.einsum("ij,ij->i", e2, q) / det
    t[~np.isfinite(t)] = np.inf
    return np.maximum(t, 0.0)
