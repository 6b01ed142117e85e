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
