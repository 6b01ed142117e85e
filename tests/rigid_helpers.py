"""Test helpers shared across folders (unique name: conftest.py files shadow each other)."""

from __future__ import annotations

import numpy as np
import trimesh


def random_rigid(rng: np.random.Generator, translation_scale: float = 0.1) -> np.ndarray:
    """A random proper rigid transform (4, 4)."""
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    T = np.eye(4)
    T[:3, :3] = trimesh.transformations.quaternion_matrix(q)[:3, :3]
    T[:3, 3] = rng.normal(scale=translation_scale, size=3)
    return T
