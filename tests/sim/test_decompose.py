"""Collision shapes: hull for convex or tiny open meshes, cached CoACD parts otherwise."""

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


def test_tiny_open_mesh_uses_its_hull_and_a_low_poly_box_is_convex():
    box = trimesh.creation.box([0.05, 0.04, 0.03])  # 12 faces
    assert "convex" in collision_shape(box).reason
    open_box = trimesh.Trimesh(box.vertices, box.faces[:10])  # one side missing
    shape = collision_shape(open_box)
    assert shape.method == "hull" and "tiny" in shape.reason


def test_low_poly_concave_mesh_is_decomposed_not_filled(tmp_path):
    """A 20-face L extrusion: its hull would fill the notch (the jaws hit it in physics)."""
    mesh = dexnet.objects.load("builtin/extrusion-01").mesh
    assert len(mesh.faces) < DecompositionConfig().min_faces and mesh.is_watertight
    assert mesh.volume < 0.8 * mesh.convex_hull.volume
    shape = collision_shape(mesh, DecompositionConfig(cache_dir=tmp_path))
    assert shape.method == "coacd" and len(shape.parts) >= 2
    volume = sum(trimesh.convex.convex_hull(p).volume for p in shape.parts)
    assert volume < 0.9 * mesh.convex_hull.volume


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


def test_a_decomposition_that_times_out_is_not_waited_for_twice(tmp_path):
    """A CoACD run stopped by the timeout gives the hull and is remembered, not retried."""
    mesh = dexnet.objects.load("builtin/union-00").mesh
    config = DecompositionConfig(cache_dir=tmp_path, min_faces=4, timeout=0.01)
    first = collision_shape(mesh, config)
    assert first.method == "hull" and "took over" in first.reason and first.seconds > 0
    (marker,) = tmp_path.glob("*.failed.json")
    again = collision_shape(mesh, config)
    assert again.method == "hull" and "before" in again.reason and again.seconds == 0.0
    np.testing.assert_array_equal(again.parts[0], first.parts[0])
    marker.unlink()  # the documented retry: delete the marker
    retried = collision_shape(mesh, config.model_copy(update={"timeout": 300.0}))
    assert retried.method == "coacd" and len(retried.parts) >= 2


def test_a_mesh_of_convex_pieces_is_collided_as_its_pieces(tmp_path):
    """random_urdfs objects are overlapping closed convex solids: their own decomposition."""
    mesh = dexnet.objects.load("pybullet/random_urdfs/005").mesh
    pieces = mesh.split(only_watertight=False)
    assert len(pieces) >= 2
    shape = collision_shape(mesh, DecompositionConfig(cache_dir=tmp_path))
    assert shape.method == "components" and len(shape.parts) == len(pieces)
    assert not list(tmp_path.iterdir())  # no CoACD run, nothing cached
    again = collision_shape(mesh.copy(), DecompositionConfig(cache_dir=tmp_path))
    assert again.parts[0] is shape.parts[0]  # split once per mesh content in a process
    assert not shape.parts[0].flags.writeable  # shared, so read-only
    # the parts' hulls are the pieces: same total volume, and every mesh vertex on a part
    volume = sum(trimesh.convex.convex_hull(p).volume for p in shape.parts)
    assert volume == pytest.approx(sum(p.volume for p in pieces), rel=1e-9)
    on_part = np.zeros(len(mesh.vertices), dtype=bool)
    for part in shape.parts:
        on_part |= (np.abs(mesh.vertices[:, None, :] - part[None]).max(axis=2) < 1e-12).any(1)
    assert on_part.all()


def test_pieces_that_are_not_all_convex_are_decomposed(tmp_path):
    """One convex box and one L-shaped extrusion: the L needs CoACD, so the whole mesh does."""
    box = trimesh.creation.box([0.02, 0.02, 0.02])
    notch = dexnet.objects.load("builtin/extrusion-01").mesh.copy()
    notch.apply_translation([0.2, 0.0, 0.0])
    mesh = trimesh.util.concatenate([box, notch])
    shape = collision_shape(mesh, DecompositionConfig(cache_dir=tmp_path, min_faces=4))
    assert shape.method == "coacd"
    assert collision_shape(mesh, DecompositionConfig(method="hull")).method == "hull"


def test_a_flat_closed_piece_does_not_pass_as_convex():
    """Two back-to-back triangles are closed but have no hull: CoACD decides, no crash."""
    from dexnet.sim.decompose import _convex_components

    box = trimesh.creation.box([0.02, 0.02, 0.02])
    sheet = trimesh.Trimesh(
        [[0.1, 0, 0], [0.12, 0, 0], [0.1, 0.02, 0]], [[0, 1, 2], [0, 2, 1]], process=False
    )
    assert _convex_components(trimesh.util.concatenate([box, sheet])) is None
    two = trimesh.util.concatenate([box, box.copy().apply_translation([0.1, 0, 0])])
    assert len(_convex_components(two)) == 2
