"""Camera sampling per the thesis tables, presets, calibration files."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError
from render_helpers import fixture_path, make_camera

from dexnet.render import (
    CameraError,
    CameraSamplingConfig,
    FrameTransform,
    load_camera,
    read_tf,
    sample_cameras,
    write_tf,
)


def test_sampled_cameras_follow_the_dexnet2_table(rng):
    cameras = sample_cameras(rng, 300)
    positions = np.array([c.position for c in cameras])
    radius = np.linalg.norm(positions, axis=1)
    polar = np.arccos(positions[:, 2] / radius)
    focal = np.array([c.intrinsics.fx for c in cameras])
    assert radius.min() >= 0.65 and radius.max() <= 0.75
    assert polar.min() >= 0.05 * math.pi - 1e-9 and polar.max() <= 0.1 * math.pi + 1e-9
    assert focal.min() >= 520 and focal.max() <= 530 and np.ptp(focal) > 8
    assert all(c.intrinsics.fx == c.intrinsics.fy for c in cameras)
    assert all((c.intrinsics.cx, c.intrinsics.cy) == (319.5, 239.5) for c in cameras)
    for c in cameras[:20]:  # optical axis through the table center
        np.testing.assert_allclose(c.project([0.0, 0.0, 0.0]), [319.5, 239.5], atol=1e-9)


def test_presets_and_principal_point_jitter(rng):
    v3 = CameraSamplingConfig.dexnet_3()
    assert v3.radius_range == (0.5, 0.7) and v3.polar_range[0] == pytest.approx(0.01 * math.pi)
    assert CameraSamplingConfig.dexnet_2_1().polar_range[1] == pytest.approx(math.radians(10))
    config = CameraSamplingConfig(cx_offset_range=(-5, 5), width=100, height=80)
    cx = np.array([c.intrinsics.cx for c in sample_cameras(rng, 50, config)])
    assert cx.min() >= 44.5 and cx.max() <= 54.5 and np.ptp(cx) > 5
    with pytest.raises(ValidationError, match="low <= high"):
        CameraSamplingConfig(radius_range=(0.8, 0.7))
    with pytest.raises(ValidationError):
        CameraSamplingConfig(focal=3)


def test_same_seed_same_cameras():
    a = sample_cameras(np.random.default_rng(5), 3)
    b = sample_cameras(np.random.default_rng(5), 3)
    pairs = zip(a, b, strict=True)
    assert all(np.array_equal(x.T_camera_world, y.T_camera_world) for x, y in pairs)


def test_read_tf_fixture():
    tf = read_tf(fixture_path("calib/primesense.tf"))
    assert (tf.from_frame, tf.to_frame) == ("primesense_overhead", "world")
    np.testing.assert_allclose(tf.matrix[:3, 3], [0.214280, 0.004186, 0.872913])
    np.testing.assert_allclose(tf.matrix[2, :3], [0.004678, -0.219934, -0.975504], atol=1e-5)
    camera = load_camera(fixture_path("calib/primesense.intr"), fixture_path("calib/primesense.tf"))
    assert camera.T_world_camera[2, 2] < -0.9  # looking down at the table
    with pytest.raises(CameraError, match="frame"):
        load_camera(fixture_path("calib/phoxi.intr"), fixture_path("calib/primesense.tf"))


def test_tf_round_trip_and_errors(tmp_path):
    T = make_camera(polar=0.3, azimuth=1.0).T_world_camera
    write_tf(tmp_path / "cam.tf", FrameTransform("cam", "world", T))
    back = read_tf(tmp_path / "cam.tf")
    np.testing.assert_allclose(back.matrix, T, atol=2e-6)
    (tmp_path / "bad.tf").write_text("a\nb\n1 2 3\n")
    with pytest.raises(CameraError, match="6 lines"):
        read_tf(tmp_path / "bad.tf")
    (tmp_path / "skew.tf").write_text("a\nb\n0 0 0\n1 0 0\n0 2 0\n0 0 1\n")
    with pytest.raises(CameraError, match="orthonormal"):
        read_tf(tmp_path / "skew.tf")
    np.save(tmp_path / "pose.npy", T)
    (tmp_path / "c.intr").write_text(make_camera().intrinsics.to_json())
    camera = load_camera(tmp_path / "c.intr", tmp_path / "pose.npy")
    np.testing.assert_allclose(camera.T_world_camera, T, atol=1e-12)
