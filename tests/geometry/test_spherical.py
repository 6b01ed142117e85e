from __future__ import annotations

import numpy as np
import pytest

from dexnet.geometry import (
    camera_pose_from_spherical,
    camera_pose_looking_at,
    invert_transform,
    is_rigid_transform,
    sample_camera_poses,
    spherical_to_cartesian,
    transform_points,
)


def assert_looks_at(poses: np.ndarray, target: np.ndarray) -> None:
    """The target lies on the camera +z axis, in front of the camera."""
    in_camera = transform_points(invert_transform(poses), target)
    np.testing.assert_allclose(in_camera[..., :2], 0.0, atol=1e-12)
    assert np.all(in_camera[..., 2] > 0)


def test_spherical_to_cartesian() -> None:
    np.testing.assert_allclose(spherical_to_cartesian(2.0, 0.0, 1.3), [0, 0, 2.0], atol=1e-15)
    np.testing.assert_allclose(spherical_to_cartesian(1.0, np.pi / 2, 0.0), [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(
        spherical_to_cartesian(1.0, np.pi / 2, np.pi / 2), [0, 1, 0], atol=1e-15
    )
    rng = np.random.default_rng(0)
    radius, polar, azimuth = rng.uniform(0.1, 3.0, (3, 100))
    points = spherical_to_cartesian(radius, polar, azimuth)
    assert points.shape == (100, 3)
    np.testing.assert_allclose(np.linalg.norm(points, axis=1), radius)
    np.testing.assert_allclose(np.arccos(points[:, 2] / radius), polar)


def test_looking_at_axes_follow_opencv() -> None:
    # Camera on the +x side at table height, looking back along -x, world z up.
    pose = camera_pose_looking_at([1.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    rotation = pose[:3, :3]
    np.testing.assert_allclose(rotation[:, 2], [-1, 0, 0], atol=1e-15)  # forward
    np.testing.assert_allclose(rotation[:, 1], [0, 0, -1], atol=1e-15)  # image down = world down
    np.testing.assert_allclose(rotation[:, 0], [0, 1, 0], atol=1e-15)  # image right = world +y
    np.testing.assert_array_equal(pose[:3, 3], [1.0, 0.0, 0.0])
    assert bool(is_rigid_transform(pose, tol=1e-12))


def test_looking_at_random_poses() -> None:
    rng = np.random.default_rng(1)
    eyes = rng.uniform(-1, 1, (200, 3)) + np.array([0.0, 0.0, 2.0])
    targets = rng.uniform(-0.2, 0.2, (200, 3))
    poses = camera_pose_looking_at(eyes, targets)
    assert poses.shape == (200, 4, 4)
    assert np.all(is_rigid_transform(poses, tol=1e-12))
    assert_looks_at(poses, targets[:, None, :])
    np.testing.assert_allclose(poses[:, :3, 3], eyes)
    # up = +z appears up in the image: camera +y (image down) has negative world z.
    assert np.all(poses[:, 2, 1] < 0)
    # camera x is horizontal (no roll)
    np.testing.assert_allclose(poses[:, 2, 0], 0.0, atol=1e-15)


def test_looking_at_straight_down_uses_documented_fallback() -> None:
    pose = camera_pose_looking_at([0.0, 0.0, 0.7], [0.0, 0.0, 0.0])
    assert bool(is_rigid_transform(pose, tol=1e-12))
    np.testing.assert_allclose(pose[:3, 2], [0, 0, -1], atol=1e-15)
    np.testing.assert_allclose(pose[:3, 1], [1, 0, 0], atol=1e-15)  # image down = world +x
    np.testing.assert_allclose(pose, camera_pose_from_spherical(0.7, 0.0, 0.0), atol=1e-15)
    looking_up = camera_pose_looking_at([0.0, 0.0, -1.0], [0.0, 0.0, 0.0])
    assert bool(is_rigid_transform(looking_up, tol=1e-12))
    np.testing.assert_allclose(looking_up[:3, 2], [0, 0, 1], atol=1e-15)
    along_x = camera_pose_looking_at([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], up=[1.0, 0.0, 0.0])
    assert bool(is_rigid_transform(along_x, tol=1e-12))


def test_looking_at_errors() -> None:
    with pytest.raises(ValueError, match="coincide"):
        camera_pose_looking_at([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"up .* zero-length"):
        camera_pose_looking_at([1.0, 2.0, 3.0], [0.0, 0.0, 0.0], up=[0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"eye must have shape \(\.\.\., 3\), got shape \(2,\)"):
        camera_pose_looking_at([1.0, 2.0], [0.0, 0.0, 0.0])


def test_spherical_pose_geometry() -> None:
    rng = np.random.default_rng(2)
    radius = rng.uniform(0.65, 0.75, 500)
    polar = rng.uniform(0.05 * np.pi, 0.1 * np.pi, 500)
    azimuth = rng.uniform(0, 2 * np.pi, 500)
    target = np.array([0.05, -0.02, 0.01])
    poses = camera_pose_from_spherical(radius, polar, azimuth, target=target)
    assert poses.shape == (500, 4, 4)
    assert np.all(is_rigid_transform(poses, tol=1e-12))
    assert_looks_at(poses, target)
    np.testing.assert_allclose(np.linalg.norm(poses[:, :3, 3] - target, axis=1), radius)
    offset = poses[:, :3, 3] - target
    np.testing.assert_allclose(np.arccos(offset[:, 2] / radius), polar, atol=1e-12)
    # Above the table looking down obliquely: image down has negative world z ...
    assert np.all(poses[:, 2, 1] < 0)
    # ... and the pose equals look-at with world z up.
    np.testing.assert_allclose(poses, camera_pose_looking_at(poses[:, :3, 3], target), atol=1e-12)


def test_spherical_pose_at_polar_zero() -> None:
    azimuth = np.linspace(0, 2 * np.pi, 9)
    poses = camera_pose_from_spherical(0.7, 0.0, azimuth)
    assert np.all(is_rigid_transform(poses, tol=1e-12))
    np.testing.assert_allclose(poses[:, :3, 3], np.broadcast_to([0, 0, 0.7], (9, 3)), atol=1e-15)
    np.testing.assert_allclose(poses[:, :3, 2], np.broadcast_to([0, 0, -1.0], (9, 3)), atol=1e-15)
    expected_down = np.stack([np.cos(azimuth), np.sin(azimuth), 0 * azimuth], axis=1)
    np.testing.assert_allclose(poses[:, :3, 1], expected_down, atol=1e-15)
    # continuous in polar at 0
    nearby = camera_pose_from_spherical(0.7, 1e-8, azimuth)
    np.testing.assert_allclose(nearby, poses, atol=1e-7)


def test_roll_rotates_about_the_optical_axis() -> None:
    base = camera_pose_from_spherical(0.7, 0.3, 1.0)
    rolled = camera_pose_from_spherical(0.7, 0.3, 1.0, roll=np.pi / 2)
    np.testing.assert_allclose(rolled[:3, 2], base[:3, 2], atol=1e-15)
    np.testing.assert_allclose(rolled[:3, 3], base[:3, 3], atol=1e-15)
    np.testing.assert_allclose(rolled[:3, 0], base[:3, 1], atol=1e-15)  # x turns towards y
    np.testing.assert_allclose(rolled[:3, 1], -base[:3, 0], atol=1e-15)


def test_spherical_pose_rejects_bad_radius() -> None:
    with pytest.raises(ValueError, match=r"radius .* must be > 0"):
        camera_pose_from_spherical(0.0, 0.1, 0.0)


def test_sample_camera_poses_ranges_and_reproducibility() -> None:
    kwargs = {"radius_range": (0.65, 0.75), "polar_range": (0.05 * np.pi, 0.1 * np.pi)}
    poses = sample_camera_poses(np.random.default_rng(3), 2000, **kwargs)
    assert poses.shape == (2000, 4, 4)
    assert np.all(is_rigid_transform(poses, tol=1e-12))
    assert_looks_at(poses, np.zeros(3))
    radius = np.linalg.norm(poses[:, :3, 3], axis=1)
    polar = np.arccos(poses[:, 2, 3] / radius)
    azimuth = np.mod(np.arctan2(poses[:, 1, 3], poses[:, 0, 3]), 2 * np.pi)
    assert 0.65 <= radius.min() and radius.max() <= 0.75
    assert 0.05 * np.pi - 1e-12 <= polar.min() and polar.max() <= 0.1 * np.pi + 1e-12
    # uniform in each coordinate: means near the midpoints, azimuth covers the circle
    assert abs(radius.mean() - 0.70) < 0.003
    assert abs(polar.mean() - 0.075 * np.pi) < 0.003
    assert abs(azimuth.mean() - np.pi) < 0.1
    assert np.histogram(azimuth, bins=8, range=(0, 2 * np.pi))[0].min() > 180
    again = sample_camera_poses(np.random.default_rng(3), 2000, **kwargs)
    np.testing.assert_array_equal(poses, again)


def test_sample_camera_poses_roll_and_target() -> None:
    rng = np.random.default_rng(4)
    target = (0.1, 0.2, 0.0)
    poses = sample_camera_poses(
        rng, 300, (0.5, 0.7), (0.01 * np.pi, 0.1 * np.pi), roll_range=(-0.5, 0.5), target=target
    )
    assert_looks_at(poses, np.array(target))
    # With roll, camera x is no longer horizontal; its tilt is bounded by the roll range.
    tilt = np.abs(np.arcsin(poses[:, 2, 0] / np.sin(np.arccos(-poses[:, 2, 2]))))
    assert tilt.max() > 0.3 and tilt.max() <= 0.5 + 1e-9


def test_sample_camera_poses_validates_ranges() -> None:
    rng = np.random.default_rng(5)
    with pytest.raises(ValueError, match="polar_range must be \\(low, high\\) with low <= high"):
        sample_camera_poses(rng, 3, (0.6, 0.7), (0.3, 0.1))
    with pytest.raises(ValueError, match="radius_range must be within"):
        sample_camera_poses(rng, 3, (0.0, 0.7), (0.1, 0.3))
    with pytest.raises(ValueError, match="n must be a non-negative integer"):
        sample_camera_poses(rng, 2.5, (0.6, 0.7), (0.1, 0.3))
    assert sample_camera_poses(rng, 0, (0.6, 0.7), (0.1, 0.3)).shape == (0, 4, 4)
