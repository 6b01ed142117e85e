"""Tolerances and fixed numbers used across dexnet, each with the reason for its value."""

from __future__ import annotations

#: Relative tolerance when deciding whether two unit normals are parallel (coplanar hull faces).
#: 1e-6 rad is far below the angle between neighbouring faces of any mesh we tessellate
#: (a 1024-segment cylinder has 6e-3 rad) and far above float64 round-off on hull normals.
NORMAL_PARALLEL_TOL = 1e-6

#: Vertices closer than this (meters) are merged during repair; 1e-8 m is below any
#: scanner or CAD precision and above float32 round-off of coordinates of order 1 m.
MERGE_VERTEX_TOL = 1e-8

#: Triangles with area below this (m²) are degenerate and dropped during repair.
DEGENERATE_AREA_TOL = 1e-14

#: A mesh whose largest extent exceeds this (meters) is assumed to be in the wrong units
#: (millimeters or centimeters): graspable objects are under 2 m across.
MAX_PLAUSIBLE_EXTENT = 2.0

#: A mesh whose largest extent is below this (meters) is assumed to be in the wrong units
#: (e.g. kilometers) or broken: a 2 mm object cannot be grasped by any gripper we model.
MIN_PLAUSIBLE_EXTENT = 0.002

#: Default object mass (kg). Dex-Net 2.0 assigns 1.0 kg to every object (thesis 4.2.2) and
#: Dex-Net 3.0 perturbs gravity on a 1 kg object (thesis 7.7.3).
DEFAULT_MASS = 1.0
