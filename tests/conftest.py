"""Shared fixtures: small meshes written to temporary files."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


@pytest.fixture
def asymmetric_mesh() -> trimesh.Trimesh:
    """A watertight, asymmetric solid (union of two offset boxes), meters."""
    a = trimesh.creation.box([0.08, 0.03, 0.02])
    b = trimesh.creation.box([0.02, 0.05, 0.015])
    b.apply_translation([0.025, 0.02, 0.004])
    mesh = trimesh.boolean.union([a, b], engine="manifold")
    assert mesh.is_watertight
    return mesh


def random_rigid(rng: np.random.Generator, translation_scale: float = 0.1) -> np.ndarray:
    """A random proper rigid transform (4, 4)."""
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    T = np.eye(4)
    T[:3, :3] = trimesh.transformations.quaternion_matrix(q)[:3, :3]
    T[:3, 3] = rng.normal(scale=translation_scale, size=3)
    return T
