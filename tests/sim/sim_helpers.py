"""Poses shared by the physics tests."""

from __future__ import annotations

import numpy as np

#: Top-down grasp frame: closing axis along world x, approach along world -z.
TOP_DOWN = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])


def top_down(x: float, y: float, z: float) -> np.ndarray:
    """(4, 4) T_world_grasp of a top-down grasp closing along world x at (x, y, z)."""
    T = np.eye(4)
    T[:3, :3] = TOP_DOWN
    T[:3, 3] = [x, y, z]
    return T
