"""Depth rendering against closed-form depths and between backends."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from render_helpers import make_camera, pixel_rays_world

from dexnet.render import (
    LABEL_BIN,
    LABEL_NONE,
    LABEL_TABLE,
    Scene,
    SceneObject,
    bin_walls,
    object_label,
    place_on_table,
    render,
    sample_cameras,
)


def box_scene(height=0.05, half=0.04, theta=0.0):
    box = trimesh.creation.box([2 * half, 2 * half, height])
    T = np.eye(4)
    T[:3, :3] = trimesh.transformations.rotation_matrix(theta, [0, 0, 1])[:3, :3]
    T[2, 3] = height / 2
    return Scene((SceneObject(box, T, "box"),))


@pytest.mark.parametrize("height", [0.5, 0.7, 0.9])
def test_table_plane_renders_its_distance_everywhere(backend, height):
    camera = make_camera(radius=height)
    depth, mask = render(Scene(), camera, backend=backend)
    assert depth.dtype == np.float32 and mask.dtype == np.uint16
    assert np.all(mask == LABEL_TABLE)
    np.testing.assert_allclose(depth, height, atol=1e-6, rtol=0)


@pytest.mark.parametrize("polar", [0.0, 0.3])
def test_box_top_renders_closed_form_depth(backend, polar):
    height, half = 0.05, 0.04
    camera = make_camera(radius=0.7, polar=polar, azimuth=0.4)
    depth, mask = render(box_scene(height, half, theta=0.3), camera, backend=backend)
    origin, directions = pixel_rays_world(camera)
    t = (height - origin[2]) / directions[..., 2]  # camera z of the hit on the plane z = height
    hit = origin + t[..., None] * directions
    R = trimesh.transformations.rotation_matrix(0.3, [0, 0, 1])[:3, :3]
    local = hit @ R  # box frame xy
    inside = np.all(np.abs(local[..., :2]) < half - 0.002, axis=-1)
    assert inside.sum() > 1000
    assert np.all(mask[inside] == object_label(0))
    assert np.max(np.abs(depth[inside] - t[inside])) < 1e-5


def test_sphere_renders_closed_form_depth(backend):
    radius = 0.05
    sphere = trimesh.creation.icosphere(subdivisions=6, radius=radius)  # sag ~2e-6 m
    center = np.array([0.01, -0.02, radius])
    T = np.eye(4)
    T[:3, 3] = center
    camera = make_camera(radius=0.6, polar=0.25, azimuth=1.0, width=320, height=240, f=262.5)
    depth, mask = render(Scene((SceneObject(sphere, T),), table=False), camera, backend=backend)
    origin, d = pixel_rays_world(camera)
    oc = origin - center
    a, b, c = np.sum(d * d, -1), 2 * d @ oc, oc @ oc - radius**2
    disc = b * b - 4 * a * c
    t = (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a)
    normal = (origin + t[..., None] * d - center) / radius
    cos = -np.sum(normal * d, -1) / np.sqrt(a)
    away_from_rim = (disc > 0) & (cos > 0.5)  # within 60° of head-on
    assert away_from_rim.sum() > 1000
    assert np.all(mask[away_from_rim] == object_label(0))
    assert np.max(np.abs(depth[away_from_rim] - t[away_from_rim])) < 1e-5
    assert np.all(depth[disc < -1e-4] == 0) and np.all(mask[disc < -1e-4] == LABEL_NONE)


def test_deprojected_pixels_lie_on_the_mesh(gl):
    torus = trimesh.creation.torus(0.04, 0.015, major_sections=64, minor_sections=32)
    scene = Scene((place_on_table(torus, _resting(torus), 0.02, -0.01, 0.5),))
    camera = sample_cameras(np.random.default_rng(3), 1)[0]
    depth, mask = render(scene, camera, backend=gl)
    object_depth = np.where(mask == object_label(0), depth, 0)
    points = camera.point_cloud(object_depth)
    assert len(points) > 2000
    points = points[np.random.default_rng(0).choice(len(points), 1500, replace=False)]
    mesh_world = torus.copy()
    mesh_world.apply_transform(scene.objects[0].T_world_obj)
    _, distance, _ = trimesh.proximity.closest_point(mesh_world, points)
    assert distance.max() < 1e-5


def _resting(mesh):
    T = np.eye(4)
    T[2, 3] = -mesh.bounds[0, 2]
    return T


def test_mask_agrees_with_depth_discontinuities(gl):
    camera = make_camera(radius=0.7, polar=0.3, azimuth=2.0)
    depth, mask = render(box_scene(0.08), camera, backend=gl)
    assert np.array_equal(mask == LABEL_NONE, depth == 0)
    for axis in (0, 1):
        jump = np.abs(np.diff(depth, axis=axis)) > 0.03  # larger than any in-face step of this view
        changed = np.diff(mask.astype(int), axis=axis) != 0
        assert jump.any()
        assert np.all(changed[jump])


def test_opengl_matches_raycast_pixel_for_pixel(gl, raycast):
    torus = trimesh.creation.torus(0.04, 0.015, major_sections=100, minor_sections=50)
    scene = Scene((place_on_table(torus, _resting(torus), 0.03, 0.02, 1.0),))
    for camera in sample_cameras(np.random.default_rng(7), 3):
        d_gl, m_gl = render(scene, camera, backend=gl)
        d_ray, m_ray = render(scene, camera, backend=raycast)
        same = m_gl == m_ray
        assert same.mean() > 0.9995
        error = np.abs(d_gl - d_ray)[same]
        assert np.quantile(error, 0.999) < 1e-6
        assert error.max() < 1e-4  # triangle-edge ties on grazing facets


def test_heap_and_bin_labels(backend):
    rng = np.random.default_rng(1)
    boxes = []
    for i in range(3):
        T = np.eye(4)
        T[:3, 3] = [*rng.uniform(-0.08, 0.08, 2), 0.02 + 0.041 * i]
        boxes.append(SceneObject(trimesh.creation.box([0.04, 0.04, 0.04]), T, f"box{i}"))
    scene = Scene(tuple(boxes), bin=bin_walls((0.3, 0.3), height=0.08))
    camera = make_camera(radius=0.8, polar=0.2, width=320, height=240, f=262.5)
    depth, mask = render(scene, camera, backend=backend)
    labels = set(np.unique(mask).tolist())
    assert {LABEL_TABLE, LABEL_BIN, object_label(0), object_label(2)} <= labels
    assert np.all(depth[mask > 0] > 0)


def test_mesh_list_form_and_table_flag(gl):
    box = trimesh.creation.box([0.05, 0.05, 0.05])
    T = np.eye(4)
    T[2, 3] = 0.025
    camera = make_camera()
    mask = render([(box, T)], camera, table=False, backend=gl)[1]
    assert set(np.unique(mask).tolist()) == {LABEL_NONE, object_label(0)}
    depth_table, _ = render([(box, T)], camera, backend=gl)
    assert np.all(depth_table > 0)
