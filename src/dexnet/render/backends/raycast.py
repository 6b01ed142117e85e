"""Reference ray caster: one ray per pixel center through Embree, depth in float64.

Embree (``pip install embreex``) finds the first triangle along each ray; the depth is
then recomputed from that triangle's plane in float64 (``z = (n · p0) / (n · r)`` for the
ray ``r = K⁻¹ (u, v, 1)``), so values are exact up to float64 round-off and the final cast
to float32. Slow (a BVH build per render) and meant for tests and cross-checks.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import trimesh
from numpy.typing import NDArray

from dexnet.errors import BackendUnavailableError
from dexnet.render.backends import Backend, RenderItem
from dexnet.render.backends.frustum import visible_depth_range

__all__ = ["RaycastBackend", "pixel_rays"]


def pixel_rays(intrinsics) -> NDArray[np.float64]:
    """(height, width, 3) float64 camera-frame rays ``K⁻¹ (u, v, 1)`` through pixel centers."""
    rows, cols = np.indices(intrinsics.shape, dtype=np.float64)
    return intrinsics.deproject(np.stack([cols, rows], axis=-1), 1.0)


class RaycastBackend(Backend):
    """Ray cast with trimesh + embreex; see the module docstring."""

    name = "raycast"

    def __init__(self) -> None:
        try:
            from trimesh.ray.ray_pyembree import RayMeshIntersector
        except Exception as error:
            raise BackendUnavailableError(
                f"the raycast backend needs Embree ({error}); install it with `pip install embreex`"
            ) from error
        self._intersector = RayMeshIntersector

    def render(
        self, items: Sequence[RenderItem], camera
    ) -> tuple[NDArray[np.float32], NDArray[np.uint16]]:
        """Render ``items`` seen by ``camera``; see :meth:`Backend.render`.

        Parameters
        ----------
        items : sequence of (trimesh.Trimesh, (4, 4) float, int)
            Meshes in their own frames (meters), their poses ``T_world_mesh`` and labels
            (1..65535).
        camera : dexnet.render.Camera
            Intrinsics (image size, pixels) and ``T_camera_world``.

        Returns
        -------
        depth : (height, width) float32
            Camera-frame z of the first surface hit by the ray through each pixel center,
            meters (computed in float64, then cast); 0 = nothing hit.
        labels : (height, width) uint16
            Label of the hit surface; 0 where nothing is hit.
        """
        height, width = camera.shape
        depth = np.zeros(height * width, np.float32)
        labels = np.zeros(height * width, np.uint16)
        if visible_depth_range(items, camera) is None:
            return depth.reshape(height, width), labels.reshape(height, width)
        vertices, faces, face_labels, offset = [], [], [], 0
        for mesh, T_world_mesh, label in items:
            T = camera.T_camera_world @ T_world_mesh
            vertices.append(np.asarray(mesh.vertices, np.float64) @ T[:3, :3].T + T[:3, 3])
            faces.append(np.asarray(mesh.faces) + offset)
            face_labels.append(np.full(len(mesh.faces), label, np.uint16))
            offset += len(mesh.vertices)
        vertices, faces = np.concatenate(vertices), np.concatenate(faces)
        scene = trimesh.Trimesh(vertices, faces, process=False)
        rays = pixel_rays(camera.intrinsics).reshape(-1, 3)
        directions = rays / np.linalg.norm(rays, axis=1, keepdims=True)
        hit = self._intersector(scene).intersects_first(np.zeros_like(directions), directions)
        valid = hit >= 0
        triangles = vertices[faces[hit[valid]]]
        normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
        z = np.einsum("ij,ij->i", normals, triangles[:, 0])
        z /= np.einsum("ij,ij->i", normals, rays[valid])
        keep = z > 0
        index = np.flatnonzero(valid)[keep]
        depth[index] = z[keep]
        labels[index] = np.concatenate(face_labels)[hit[index]]
        return depth.reshape(height, width), labels.reshape(height, width)
