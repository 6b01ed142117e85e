"""Collision shapes: hull for convex or tiny meshes, cached CoACD parts otherwise."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import dexnet
from dexnet.sim import DecompositionConfig, collision_shape

pytest.importorskip("coacd")


def test_convex_mesh_uses_its_hull():
    box = trimesh.creation.box([0.05, 0.04, 0.03]).subdivide()
    shape = collision_shape(box, DecompositionConfig())
    assert shape.method == "hull" and "convex" in shape.reason
    assert len(shape.parts) == 1


def test_tiny_mesh_uses_its_hull():
    shape = collision_shape(trimesh.creation.box([0.05, 0.04, 0.03]))  # 12 faces
    assert shape.method == "hull" and "tiny" in shape.reason


def test_concave_mesh_is_decomposed_once_and_then_read_from_the_cache(tmp_path):
    mesh = dexnet.objects.load("builtin/union-00").mesh  # an L of two boxes
    config = DecompositionConfig(cache_dir=tmp_path, min_faces=4)
    first = collision_shape(mesh, config)
    assert first.method == "coacd" and len(first.parts) >= 2
    assert len(list(tmp_path.glob("*.npz"))) == 1
    again = collision_shape(mesh, config)
    assert again.seconds == 0.0 and "cached" in again.reason
    for a, b in zip(first.parts, again.parts, strict=True):
        np.testing.assert_array_equal(a, b)
    # the parts cover the mesh: every mesh vertex lies in (or on) some part's hull
    hulls = [trimesh.convex.convex_hull(p) for p in first.parts]
    inside = np.zeros(len(mesh.vertices), dtype=bool)
    for hull in hulls:
        inside |= hull.contains(mesh.vertices) | (
            np.abs(trimesh.proximity.signed_distance(hull, mesh.vertices)) < 2e-3
        )
    assert inside.all()
    # a different setting is a different cache entry
    collision_shape(mesh, config.model_copy(update={"threshold": 0.2}))
    assert len(list(tmp_path.glob("*.npz"))) == 2


def test_hull_method_never_decomposes():
    mesh = dexnet.objects.load("builtin/union-00").mesh
    shape = collision_shape(mesh, DecompositionConfig(method="hull"))
    assert shape.method == "hull" and len(shape.parts) == 1
