"""Uniform surface sampling."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from dexnet.errors import InvalidMeshError
from dexnet.sampling import sample_surface


def test_points_lie_on_their_faces_with_outward_normals(asymmetric_mesh, rng):
    points, normals, faces = sample_surface(asymmetric_mesh, 2000, rng)
    assert points.shape == normals.shape == (2000, 3) and faces.shape == (2000,)
    tri = asymmetric_mesh.triangles[faces]
    bary = trimesh.triangles.points_to_barycentric(tri, points)
    assert (bary > -1e-9).all() and np.allclose(bary.sum(axis=1), 1.0)
    np.testing.assert_allclose(normals, asymmetric_mesh.face_normals[faces])
    # outward: a small step along the normal leaves the solid, a step against it enters
    assert not asymmetric_mesh.contains(points + 1e-4 * normals).any()
    assert asymmetric_mesh.contains(points - 1e-4 * normals).all()


def test_uniform_by_area(rng):
    box = trimesh.creation.box((0.1, 0.02, 0.01))  # faces of very different areas
    n = 40_000
    _, normals, _ = sample_surface(box, n, rng)
    areas = {0: 0.02 * 0.01, 1: 0.1 * 0.01, 2: 0.1 * 0.02}  # face pairs normal to x, y, z
    total = 2 * sum(areas.values())
    for axis, area in areas.items():
        expected = 2 * area / total
        observed = np.mean(np.abs(normals[:, axis]) > 0.5)
        assert abs(observed - expected) < 4 * np.sqrt(expected * (1 - expected) / n)


def test_uniform_within_a_triangle(rng):
    tri = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    points, _, _ = sample_surface(tri, 20_000, rng)
    # the triangle x + y < 1/2 is a quarter of the area
    assert abs(np.mean(points[:, 0] + points[:, 1] < 0.5) - 0.25) < 0.015
    np.testing.assert_allclose(points[:, :2].mean(axis=0), [1 / 3, 1 / 3], atol=0.01)


def test_seeded():
    box = trimesh.creation.box((0.05, 0.03, 0.02))
    a = sample_surface(box, 50, np.random.default_rng(3))
    b = sample_surface(box, 50, np.random.default_rng(3))
    c = sample_surface(box, 50, np.random.default_rng(4))
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x, y)
    assert not np.array_equal(a[0], c[0])


def test_errors(rng):
    with pytest.raises(ValueError, match="non-negative"):
        sample_surface(trimesh.creation.box(), -1, rng)
    empty = trimesh.Trimesh(np.zeros((3, 3)), [[0, 1, 2]], process=False)
    with pytest.raises(InvalidMeshError, match="area"):
        sample_surface(empty, 5, rng)
    assert sample_surface(trimesh.creation.box(), 0, rng)[0].shape == (0, 3)
