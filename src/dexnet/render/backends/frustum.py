"""The depth range of a scene's visible geometry, for near/far clipping planes.

Each mesh is bounded by its axis-aligned box (mesh frame). When all eight corners lie in
front of the camera their camera-frame z values bound the mesh; otherwise the box faces are
clipped against the view frustum (Sutherland-Hodgman) and the surviving vertices bound the
visible part. A mesh whose box lies entirely outside one frustum plane is invisible.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from dexnet.render.tolerances import DEPTH_RANGE_MARGIN, MIN_NEAR_DEPTH

__all__ = ["frustum_planes", "visible_depth_range"]

# corner index = x + 2 y + 4 z (bits select min/max bounds); faces listed cyclically
_BOX_FACES = np.array(
    [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
)
_CORNER_BITS = np.array([[i & 1, (i >> 1) & 1, (i >> 2) & 1] for i in range(8)])


def frustum_planes(intrinsics) -> NDArray[np.float64]:
    """(5, 4) float64 planes ``(n, d)`` with ``n · p + d >= 0`` inside, camera frame.

    Side planes pass through the camera center and the outer pixel edges
    (u = -0.5, u = width - 0.5, v = -0.5, v = height - 0.5); the fifth is z >= MIN_NEAR_DEPTH.
    """
    fx, fy, s, cx, cy = intrinsics.fx, intrinsics.fy, intrinsics.skew, intrinsics.cx, intrinsics.cy
    w, h = intrinsics.width, intrinsics.height
    return np.array(
        [
            [fx, s, cx + 0.5, 0.0],
            [-fx, -s, w - 0.5 - cx, 0.0],
            [0.0, fy, cy + 0.5, 0.0],
            [0.0, -fy, h - 0.5 - cy, 0.0],
            [0.0, 0.0, 1.0, -MIN_NEAR_DEPTH],
        ]
    )


def _clip_polygon(polygon: NDArray[np.float64], planes: NDArray[np.float64]) -> NDArray:
    """Clip a convex (k, 3) polygon to the half-spaces ``planes``; (m, 3), m may be 0."""
    for plane in planes:
        if len(polygon) == 0:
            break
        side = polygon @ plane[:3] + plane[3]
        out = []
        for i in range(len(polygon)):
            j = (i + 1) % len(polygon)
            if side[i] >= 0:
                out.append(polygon[i])
            if (side[i] >= 0) != (side[j] >= 0):
                t = side[i] / (side[i] - side[j])
                out.append(polygon[i] + t * (polygon[j] - polygon[i]))
        polygon = np.array(out).reshape(-1, 3)
    return polygon


def visible_depth_range(items: Sequence, camera) -> tuple[float, float] | None:
    """Near and far clipping depths enclosing every visible surface, or None.

    Parameters
    ----------
    items : sequence of (trimesh.Trimesh, (4, 4) float, int)
        Meshes, poses ``T_world_mesh`` and labels.
    camera : dexnet.render.Camera

    Returns
    -------
    (near, far) : tuple of float or None
        Meters, ``MIN_NEAR_DEPTH <= near < far``, padded by ``DEPTH_RANGE_MARGIN``; None
        when no mesh can be seen (the camera looks away from the scene).
    """
    planes = frustum_planes(camera.intrinsics)
    low, high = np.inf, -np.inf
    for mesh, T_world_mesh, _ in items:
        bounds = np.asarray(mesh.bounds, dtype=np.float64)
        corners = bounds[_CORNER_BITS, [0, 1, 2]]
        T = camera.T_camera_world @ T_world_mesh
        corners = corners @ T[:3, :3].T + T[:3, 3]
        sides = corners @ planes[:, :3].T + planes[:, 3]  # (8, 5)
        if np.any(np.all(sides < 0, axis=0)):
            continue  # the whole box is outside one plane
        if np.all(sides[:, 4] >= 0):
            z = corners[:, 2]
        else:
            clipped = [_clip_polygon(corners[face], planes) for face in _BOX_FACES]
            z = np.concatenate([c[:, 2] for c in clipped])
            if z.size == 0:
                continue
        low, high = min(low, float(z.min())), max(high, float(z.max()))
    if not np.isfinite(low):
        return None
    near = max(low * (1.0 - DEPTH_RANGE_MARGIN), MIN_NEAR_DEPTH)
    far = max(high * (1.0 + DEPTH_RANGE_MARGIN), near * (1.0 + DEPTH_RANGE_MARGIN))
    return near, far
