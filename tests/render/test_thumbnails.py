"""Grasp-aligned thumbnails: geometry, anti-aliasing, fast path vs reference."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from render_helpers import make_camera

from dexnet.grasps import ParallelJawGrasp
from dexnet.render import (
    ImageSuctionGraspBatch,
    Scene,
    SceneObject,
    ThumbnailConfig,
    extract_thumbnails,
    grasp_thumbnails,
    project_grasps,
    render,
    suction_thumbnails,
    thumbnail_affines,
)


@pytest.mark.parametrize("theta", [0.0, 0.5, np.pi / 2, 2.4])
def test_rendered_bar_lies_along_the_middle_row(gl, theta):
    bar = trimesh.creation.box([0.08, 0.012, 0.02])  # long along its x
    T = np.eye(4)
    T[:3, :3] = trimesh.transformations.rotation_matrix(theta, [0, 0, 1])[:3, :3]
    T[:3, 3] = [0.03, -0.02, 0.01]
    camera = make_camera(radius=0.7)
    depth, _ = render(Scene((SceneObject(bar, T),)), camera, backend=gl)
    # a grasp whose axis runs along the bar (so the bar fills the middle row)
    grasp = ParallelJawGrasp(T[:3, 3], T[:3, 0], 0.05)
    image = project_grasps([grasp], camera.T_camera_world, camera.intrinsics)
    thumb = grasp_thumbnails(depth, image)[0]
    assert thumb.shape == (32, 32)
    top, table = 0.7 - 0.02, 0.7
    # the bar is 0.08 m ≈ 62 px ≈ 20.6 thumbnail px long: columns 6..26 around the center 16
    np.testing.assert_allclose(thumb[16, 8:25], top, atol=1e-4)
    np.testing.assert_allclose(thumb[[0, 1, 30, 31], :], table, atol=1e-4)
    np.testing.assert_allclose(thumb[:, [0, 31]], table, atol=1e-4)  # bar ends inside
    # bar is 0.012 m ≈ 9.4 px wide = 3.1 thumbnail px: rows 15..17 are on the bar
    np.testing.assert_allclose(thumb[15:18, 12:20], top, atol=2e-3)


def test_axis_aligned_thumbnail_is_the_exact_area_resize(rng):
    image = rng.random((200, 240)).astype(np.float32)
    center = np.array([[120.0, 90.0]])
    thumb = extract_thumbnails(image, center, [0.0])[0]
    crop = image[90 - 49 : 90 + 47, 120 - 49 : 120 + 47]  # offsets s(q - 16) ± 1
    area = crop.reshape(32, 3, 32, 3).mean(axis=(1, 3))
    np.testing.assert_allclose(thumb, area, atol=1e-6)


def test_rotation_by_quarter_turn_matches_numpy_rot(rng):
    image = rng.random((200, 240)).astype(np.float32)
    config = ThumbnailConfig(crop_size=32, size=32)
    a = extract_thumbnails(image, [[120.0, 90.0]], [0.0], config)[0]
    b = extract_thumbnails(image, [[120.0, 90.0]], [np.pi / 2], config)[0]
    # angle π/2: thumbnail +u is image +v, thumbnail +v is image -u; center pixel (16, 16)
    qv, qu = np.indices((31, 32))
    qv = qv + 1
    np.testing.assert_allclose(b[qv, qu], a[qu, 32 - qv], atol=1e-5)
    assert a[16, 16] == image[90, 120]


def test_remap_matches_numpy_reference_and_edges_replicate(rng):
    image = rng.random((120, 160)).astype(np.float32)
    centers = rng.uniform([-20, -20], [180, 140], (200, 2))
    angles = rng.uniform(-np.pi, np.pi, 200)
    fast = extract_thumbnails(image, centers, angles)
    slow = extract_thumbnails(image, centers, angles, method="numpy")
    np.testing.assert_allclose(fast, slow, atol=1e-5)
    flat = np.full((50, 60), 0.7, np.float32)
    far = extract_thumbnails(flat, [[500.0, -300.0]], [1.0])
    np.testing.assert_allclose(far, 0.7, atol=1e-6)


def test_affine_maps_center_pixel_to_grasp_center():
    A = thumbnail_affines([[100.25, 50.5]], [0.7])[0]
    np.testing.assert_allclose(A @ [16, 16, 1], [100.25, 50.5])
    np.testing.assert_allclose(A @ [17, 16, 1] - A @ [16, 16, 1], 3 * np.array([np.cos(0.7),
                               np.sin(0.7)]))  # fmt: skip


def test_suction_approach_runs_along_the_middle_column():
    cols = np.indices((200, 200))[1]
    ramp = (0.5 + 0.001 * cols).astype(np.float32)  # depth grows towards +u
    grasps = ImageSuctionGraspBatch([[100.0, 100.0]], [0.0], [0.3], [0.6])
    thumb = suction_thumbnails(ramp, grasps)[0]
    assert np.all(np.diff(thumb[:, 16]) > 0)  # along the column: approach direction
    np.testing.assert_allclose(np.diff(thumb[16, :]), 0, atol=1e-6)


def test_thumbnail_config_validation():
    with pytest.raises(ValueError, match="must not exceed"):
        ThumbnailConfig(crop_size=16, size=32)
