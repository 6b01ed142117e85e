"""Tolerances and fixed numbers of :mod:`dexnet.render`, each with the reason for its value."""

from __future__ import annotations

#: Closest depth (meters) a renderer's near clipping plane may sit at. Geometry nearer than
#: 1 mm to the camera center is not a scene we sample; a positive floor keeps the
#: perspective divide and the depth buffer well conditioned.
MIN_NEAR_DEPTH = 1e-3

#: Relative margin added around the visible depth range when choosing the clipping planes,
#: so that float32 round-off in the vertex transform never clips a surface that lies exactly
#: on the range boundary (round-off is ~1e-7 relative; 1e-3 leaves ample room).
DEPTH_RANGE_MARGIN = 1e-3

#: Default largest angle (radians) between a parallel-jaw grasp axis and the table plane
#: for the grasp to count as "parallel to the table" (Dex-Net 2.0 keeps only such grasps
#: [4.1]; the thesis gives no number, 5° is our choice).
TABLE_PARALLEL_MAX_ANGLE = 0.08726646259971647  # 5 degrees

#: Meshes kept uploaded by the OpenGL backend before the least recently used is freed.
GPU_MESH_CACHE_SIZE = 256
