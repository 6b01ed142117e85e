"""3D grasp ↔ image grasp projection, visibility and table-parallel tests."""

from __future__ import annotations

import numpy as np
import trimesh
from render_helpers import make_camera

from dexnet.geometry import CameraIntrinsics, random_rotation
from dexnet.grasps import ParallelJawGrasp
from dexnet.render import (
    ImageGraspBatch,
    ImageSuctionGraspBatch,
    Scene,
    SceneObject,
    axis_parallel_to_table,
    in_image,
    project_grasps,
    project_suction_grasps,
    render,
    unoccluded,
)

INTR = CameraIntrinsics(fx=530.0, fy=520.0, cx=321.3, cy=238.2, width=640, height=480, skew=0.7)


def test_top_down_projection_closed_form():
    camera = make_camera(radius=0.7)  # image down = world +x, image right = world +y
    grasp = ParallelJawGrasp([0.02, 0.01, 0.03], [0.0, 1.0, 0.0], 0.05)
    g = project_grasps([grasp], camera.T_camera_world, camera.intrinsics)
    z = 0.7 - 0.03
    np.testing.assert_allclose(g.centers[0], [319.5 + 525 * 0.01 / z, 239.5 + 525 * 0.02 / z])
    np.testing.assert_allclose([g.angles[0], g.depths[0], g.widths[0]], [0.0, z, 525 * 0.05 / z])


def test_angle_is_the_tangent_of_the_projected_axis(rng):
    for _ in range(20):
        c = rng.uniform([-0.1, -0.1, 0.5], [0.1, 0.1, 0.9])
        a = rng.normal(size=3)
        a /= np.linalg.norm(a)
        g = project_grasps(None, np.eye(4), INTR, centers=[c], axes=[a], widths=[0.04])
        step = INTR.project(c + 1e-7 * a) - INTR.project(c)
        np.testing.assert_allclose(g.angles[0], np.arctan2(step[1], step[0]), atol=1e-6)


def test_image_to_3d_to_image_is_exact(rng):
    n = 50
    batch = ImageGraspBatch(
        rng.uniform([0, 0], [640, 480], (n, 2)), rng.uniform(-np.pi, np.pi, n),
        rng.uniform(0.4, 0.9, n), rng.uniform(10, 80, n),
    )  # fmt: skip
    grasps = batch.to_grasps(INTR)
    back = project_grasps(grasps, np.eye(4), INTR)
    np.testing.assert_allclose(back.centers, batch.centers, atol=1e-9)
    np.testing.assert_allclose(np.angle(np.exp(1j * (back.angles - batch.angles))), 0, atol=1e-9)
    np.testing.assert_allclose(back.depths, batch.depths, atol=1e-12)
    np.testing.assert_allclose(back.widths, batch.widths, rtol=1e-9)
    for g in grasps:  # approach is the optical axis, axis across it
        np.testing.assert_allclose(g.approach, [0, 0, 1], atol=1e-12)


def test_3d_to_image_to_3d_for_axes_across_the_optical_axis(rng):
    camera = make_camera(radius=0.7, polar=0.2, azimuth=0.3)
    T_world_obj = np.eye(4)
    T_world_obj[:3, :3] = random_rotation(rng)
    T_camera_obj = camera.T_camera_world @ T_world_obj
    R_obj_camera = T_camera_obj[:3, :3].T
    centers = rng.uniform(-0.05, 0.05, (30, 3))
    phi = rng.uniform(0, 2 * np.pi, 30)
    axes = np.stack([np.cos(phi), np.sin(phi), 0 * phi], -1) @ R_obj_camera.T  # ⊥ camera z
    grasps = [ParallelJawGrasp(c, a, 0.045) for c, a in zip(centers, axes, strict=True)]
    image = project_grasps(grasps, T_camera_obj, camera.intrinsics)
    back = image.to_grasps(camera.intrinsics, np.linalg.inv(T_camera_obj))
    for g, h in zip(grasps, back, strict=True):
        np.testing.assert_allclose(h.center, g.center, atol=1e-12)
        assert abs(abs(h.axis @ g.axis) - 1) < 1e-12
        assert abs(h.width - g.width) < 1e-12


def test_suction_round_trips(rng):
    n = 40
    points = rng.uniform([-0.1, -0.1, 0.5], [0.1, 0.1, 0.9], (n, 3))
    approaches = rng.normal(size=(n, 3))
    approaches /= np.linalg.norm(approaches, axis=1, keepdims=True)
    image = project_suction_grasps(points, approaches, np.eye(4), INTR)
    p, a = image.poses(INTR)
    np.testing.assert_allclose(p, points, atol=1e-12)
    np.testing.assert_allclose(a, approaches, atol=1e-12)
    np.testing.assert_allclose(image.approach_angles, np.arccos(approaches[:, 2]))
    again = project_suction_grasps(*image.poses(INTR), np.eye(4), INTR)
    np.testing.assert_allclose(again.centers, image.centers, atol=1e-9)
    assert isinstance(image, ImageSuctionGraspBatch) and len(image.to_grasps(INTR)) == n


def test_visibility_against_a_rendered_box(gl):
    box = trimesh.creation.box([0.08, 0.08, 0.06])
    T = np.eye(4)
    T[2, 3] = 0.03
    camera = make_camera(radius=0.7, polar=0.2)
    depth, _ = render(Scene((SceneObject(box, T),)), camera, backend=gl)
    top = np.array([[0.0, 0.0, 0.06], [0.02, -0.01, 0.06]])  # on the top face
    inside = np.array([[0.0, 0.0, 0.03]])  # box center: 3 cm behind the top face
    image = project_suction_grasps(np.vstack([top, inside]), [[0, 0, -1.0]] * 3,
                                   camera.T_camera_world, camera.intrinsics)  # fmt: skip
    np.testing.assert_array_equal(unoccluded(image.centers, image.depths, depth, 0.002),
                                  [True, True, False])  # fmt: skip
    assert unoccluded(image.centers[2:], image.depths[2:], depth, 0.035).all()
    assert not unoccluded([[-5.0, 10.0]], [0.7], depth, 1.0).any()
    np.testing.assert_array_equal(in_image([[0, 0], [639.4, 479.4], [639.6, 2], [50, 50]],
                                           (480, 640), margin=0), [1, 1, 0, 1])  # fmt: skip
    assert not in_image([[10, 10]], (480, 640), margin=48).any()


def test_axis_parallel_to_table():
    axes = [[1, 0, 0], [1, 0, np.tan(np.radians(4))], [1, 0, np.tan(np.radians(6))], [0, 0, 1]]
    np.testing.assert_array_equal(axis_parallel_to_table(axes), [True, True, False, False])
    T = np.eye(4)
    T[:3, :3] = trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0])[:3, :3]
    np.testing.assert_array_equal(axis_parallel_to_table([[0, 0, 1]], T), [True])


def test_save_and_load(tmp_path, rng):
    batch = ImageGraspBatch(rng.random((3, 2)), rng.random(3), rng.random(3), rng.random(3))
    batch.save(tmp_path / "g.npz")
    back = ImageGraspBatch.load(tmp_path / "g.npz")
    np.testing.assert_array_equal(back.centers, batch.centers)
    assert len(back[1:]) == 2 and back[0].endpoints.shape == (1, 2, 2)
