"""Shared objects and poses for the physics tests."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

pytest.importorskip("mujoco")

from dexnet.objects import make_object
from dexnet.sim import SimConfig


@pytest.fixture(scope="session")
def bar():
    """A 3 × 10 × 3 cm box (1 kg); its object frame has the 10 cm side along x (PCA)."""
    obj = make_object(trimesh.creation.box([0.03, 0.10, 0.03]), key="bar")
    assert np.allclose(obj.extents, [0.10, 0.03, 0.03])
    return obj


@pytest.fixture(scope="session")
def T_bar():
    """The bar lying on the table, long side along world y, center at (0, 0, 0.015)."""
    T = np.eye(4)
    T[:3, :3] = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]
    T[2, 3] = 0.015
    return T


@pytest.fixture(scope="session")
def convex_cache(request):
    """A decomposition cache that survives test sessions (pytest's cache directory)."""
    cache = getattr(request.config, "cache", None)  # absent under -p no:cacheprovider
    if cache is None:
        return request.getfixturevalue("tmp_path_factory").mktemp("dexnet-convex")
    return cache.mkdir("dexnet-convex")


@pytest.fixture
def fast_config():
    """Hull collision shapes (no CoACD) for tests that do not test decomposition."""
    return SimConfig(decomposition={"method": "hull"})
