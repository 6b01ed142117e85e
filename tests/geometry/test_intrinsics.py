from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from dexnet.errors import DexnetError, IntrinsicsError
from dexnet.geometry import CameraIntrinsics

PRIMESENSE_JSON = (
    '{"_cy": 239.5, "_cx": 319.5, "_fy": 525.0, "_height": 480, "_fx": 525.0, '
    '"_width": 640, "_skew": 0.0, "_K": 0, "_frame": "primesense_overhead"}'
)


@pytest.fixture
def primesense() -> CameraIntrinsics:
    return CameraIntrinsics(
        fx=525.0, fy=525.0, cx=319.5, cy=239.5, width=640, height=480, frame="primesense_overhead"
    )


@pytest.fixture
def skewed() -> CameraIntrinsics:
    return CameraIntrinsics(fx=520.0, fy=530.0, cx=50.3, cy=40.7, skew=3.0, width=100, height=80)


def test_k_matrix_includes_skew(skewed: CameraIntrinsics) -> None:
    expected = np.array([[520.0, 3.0, 50.3], [0.0, 530.0, 40.7], [0.0, 0.0, 1.0]])
    np.testing.assert_array_equal(skewed.K, expected)
    assert skewed.shape == (80, 100)


def test_project_matches_k_matrix(skewed: CameraIntrinsics) -> None:
    rng = np.random.default_rng(0)
    points = rng.uniform([-0.2, -0.2, 0.4], [0.2, 0.2, 1.0], (200, 3))
    homogeneous = points @ skewed.K.T
    expected = homogeneous[:, :2] / homogeneous[:, 2:]
    np.testing.assert_allclose(skewed.project(points), expected, atol=1e-10)


def test_principal_point_and_pixel_center_convention(primesense: CameraIntrinsics) -> None:
    np.testing.assert_allclose(primesense.project([0.0, 0.0, 0.7]), [319.5, 239.5])
    # A point at the center of pixel [row 10, col 20] projects to (u, v) = (20, 10).
    point = primesense.deproject([20.0, 10.0], 0.5)
    pixels, inside = primesense.project_to_pixels(point)
    assert pixels.tolist() == [20, 10] and bool(inside)


def test_project_deproject_round_trip(skewed: CameraIntrinsics) -> None:
    rng = np.random.default_rng(1)
    points = rng.uniform([-0.3, -0.3, 0.2], [0.3, 0.3, 2.0], (4, 50, 3))
    pixels = skewed.project(points)
    assert pixels.shape == (4, 50, 2)
    np.testing.assert_allclose(skewed.deproject(pixels, points[..., 2]), points, atol=1e-12)
    uv = rng.uniform(0, 100, (30, 2))
    np.testing.assert_allclose(skewed.project(skewed.deproject(uv, 0.9)), uv, atol=1e-10)


def test_project_rejects_points_behind_camera(primesense: CameraIntrinsics) -> None:
    with pytest.raises(ValueError, match="1 have z <= 0"):
        primesense.project([[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]])


def test_project_to_pixels_mask(primesense: CameraIntrinsics) -> None:
    points = np.array(
        [
            [0.0, 0.0, 1.0],  # center
            [0.0, 0.0, -1.0],  # behind
            [10.0, 0.0, 1.0],  # far right
            primesense.deproject([639.49, 479.49], 1.0),  # last pixel
            primesense.deproject([-0.51, 100.0], 1.0),  # just left of the image
        ]
    )
    pixels, inside = primesense.project_to_pixels(points)
    assert inside.tolist() == [True, False, False, True, False]
    assert pixels.dtype == np.int64
    assert pixels[0].tolist() == [320, 240]  # 319.5 rounds half up
    assert pixels[3].tolist() == [639, 479]
    assert pixels[1].tolist() == [-1, -1]


def test_deproject_image_of_plane(primesense: CameraIntrinsics) -> None:
    depth = np.full((480, 640), 0.7, dtype=np.float32)
    points = primesense.deproject_image(depth)
    assert points.shape == (480, 640, 3)
    np.testing.assert_allclose(points[..., 2], 0.7, rtol=1e-7)
    z = np.float64(np.float32(0.7))
    rows, cols = np.indices((480, 640))
    np.testing.assert_allclose(points[..., 0], (cols - 319.5) * z / 525.0, atol=1e-12)
    np.testing.assert_allclose(points[..., 1], (rows - 239.5) * z / 525.0, atol=1e-12)
    # OpenCV frame: the top-left pixel looks up and left (x < 0, y < 0).
    assert points[0, 0, 0] < 0 and points[0, 0, 1] < 0


def test_deproject_image_with_skew_inverts_projection(skewed: CameraIntrinsics) -> None:
    depth = np.random.default_rng(2).uniform(0.5, 1.0, skewed.shape).astype(np.float32)
    points = skewed.deproject_image(depth)
    rows, cols = np.indices(skewed.shape)
    np.testing.assert_allclose(skewed.project(points), np.stack([cols, rows], -1), atol=1e-9)


def test_missing_pixels_are_nan_and_excluded(primesense: CameraIntrinsics) -> None:
    depth = np.full((480, 640), 0.7, dtype=np.float32)
    depth[0, 0] = 0.0
    depth[10, 20] = np.nan
    depth[5, 5] = -0.3
    depth[6, 6] = np.inf
    points = primesense.deproject_image(depth)
    missing = np.isnan(points).any(axis=-1)
    assert np.flatnonzero(missing).tolist() == [0, 5 * 640 + 5, 6 * 640 + 6, 10 * 640 + 20]
    assert np.isnan(points[missing]).all()
    cloud = primesense.point_cloud(depth)
    assert cloud.shape == (480 * 640 - 4, 3)
    assert np.all(np.isfinite(cloud))
    np.testing.assert_array_equal(cloud, points[~missing])


def test_project_to_image_z_buffer(primesense: CameraIntrinsics) -> None:
    near = primesense.deproject([100.0, 50.0], 0.5)
    far = primesense.deproject([100.2, 49.9], 0.9)  # same pixel, farther
    other = primesense.deproject([3.0, 4.0], 0.8)
    behind = np.array([0.0, 0.0, -1.0])
    outside = primesense.deproject([-5.0, 4.0], 0.8)
    image = primesense.project_to_image(np.stack([far, near, other, behind, outside]))
    assert image.shape == (480, 640) and image.dtype == np.float32
    assert image[50, 100] == np.float32(0.5)
    assert image[4, 3] == np.float32(0.8)
    assert np.count_nonzero(image) == 2


def test_point_cloud_round_trips_through_project_to_image(skewed: CameraIntrinsics) -> None:
    depth = np.random.default_rng(3).uniform(0.5, 1.0, skewed.shape).astype(np.float32)
    depth[::7, ::3] = 0.0
    image = skewed.project_to_image(skewed.point_cloud(depth))
    np.testing.assert_allclose(image, depth, rtol=1e-6)


def test_image_shape_mismatch_raises(primesense: CameraIntrinsics) -> None:
    with pytest.raises(IntrinsicsError, match=r"\(240, 320\).*\(480, 640\)"):
        primesense.deproject_image(np.ones((240, 320), dtype=np.float32))
    with pytest.raises(IntrinsicsError, match=r"\(640, 480\)"):
        primesense.point_cloud(np.ones((640, 480), dtype=np.float32))


def test_integer_depth_image_is_rejected(primesense: CameraIntrinsics) -> None:
    with pytest.raises(ValueError, match=r"uint16.*meters"):
        primesense.deproject_image(np.ones((480, 640), dtype=np.uint16))


def test_load_original_json(tmp_path: Path, primesense: CameraIntrinsics) -> None:
    path = tmp_path / "primesense.intr"
    path.write_text(PRIMESENSE_JSON)
    loaded = CameraIntrinsics.load(path)
    assert loaded == primesense
    assert isinstance(loaded.width, int) and isinstance(loaded.fx, float)
    assert CameraIntrinsics.from_json(PRIMESENSE_JSON) == primesense


def test_save_load_round_trip_writes_original_keys(
    tmp_path: Path, skewed: CameraIntrinsics
) -> None:
    path = tmp_path / "camera.intr"
    skewed.save(path)
    data = json.loads(path.read_text())
    assert set(data) == {"_fx", "_fy", "_cx", "_cy", "_skew", "_width", "_height", "_frame", "_K"}
    assert data["_K"] == 0 and data["_width"] == 100 and data["_skew"] == 3.0
    assert CameraIntrinsics.load(path) == skewed
    assert CameraIntrinsics.from_dict(skewed.to_dict()) == skewed


def test_optional_keys_default(tmp_path: Path) -> None:
    data = json.loads(PRIMESENSE_JSON)
    del data["_skew"], data["_frame"], data["_K"]
    loaded = CameraIntrinsics.from_dict(data)
    assert loaded.skew == 0.0 and loaded.frame == "camera"


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"_fx": None}, "missing key.*_fx"),
        ({"_fy": 0.0}, "_fy must be > 0"),
        ({"_fx": -525.0}, "_fx must be > 0"),
        ({"_width": 640.5}, "_width must be a positive integer"),
        ({"_height": "480"}, "_height must be a number"),
        ({"_height": 0}, "_height must be a positive integer"),
        ({"_cx": float("nan")}, "_cx must be finite"),
        ({"_frame": 3}, "_frame must be a string"),
    ],
)
def test_bad_files_name_file_and_key(tmp_path: Path, change: dict, message: str) -> None:
    data = json.loads(PRIMESENSE_JSON)
    for key, value in change.items():
        if value is None:
            del data[key]
        else:
            data[key] = value
    path = tmp_path / "bad.intr"
    path.write_text(json.dumps(data))
    with pytest.raises(IntrinsicsError, match=message) as error:
        CameraIntrinsics.load(path)
    assert str(path) in str(error.value)


def test_unreadable_files_raise_intrinsics_error(tmp_path: Path) -> None:
    with pytest.raises(IntrinsicsError, match=r"cannot read intrinsics file .*missing\.intr"):
        CameraIntrinsics.load(tmp_path / "missing.intr")
    (tmp_path / "broken.intr").write_text("{not json")
    with pytest.raises(IntrinsicsError, match=r"broken\.intr: not valid JSON"):
        CameraIntrinsics.load(tmp_path / "broken.intr")
    (tmp_path / "list.intr").write_text("[1, 2]")
    with pytest.raises(DexnetError, match="expected a JSON object"):
        CameraIntrinsics.load(tmp_path / "list.intr")


def test_constructor_validates() -> None:
    with pytest.raises(IntrinsicsError, match="fx must be > 0"):
        CameraIntrinsics(fx=0.0, fy=1.0, cx=0.0, cy=0.0, width=10, height=10)
    with pytest.raises(IntrinsicsError, match="width must be a positive integer"):
        CameraIntrinsics(fx=1.0, fy=1.0, cx=0.0, cy=0.0, width=10.5, height=10)
    with pytest.raises(IntrinsicsError, match="skew must be finite"):
        CameraIntrinsics(fx=1.0, fy=1.0, cx=0.0, cy=0.0, skew=np.inf, width=10, height=10)
    with pytest.raises(dataclasses.FrozenInstanceError):
        CameraIntrinsics(fx=1.0, fy=1.0, cx=0.0, cy=0.0, width=10, height=10).fx = 2.0  # type: ignore[misc]


def test_crop_keeps_points_on_the_same_pixels(primesense: CameraIntrinsics) -> None:
    cropped = primesense.crop(height=96, width=96, center_u=400.5, center_v=200.5)
    assert (cropped.width, cropped.height) == (96, 96)
    assert (cropped.fx, cropped.fy, cropped.frame) == (525.0, 525.0, "primesense_overhead")
    # Perception's formula: cx' = cx + (w - 1)/2 - center.
    assert cropped.cx == pytest.approx(319.5 + 47.5 - 400.5)
    assert cropped.cy == pytest.approx(239.5 + 47.5 - 200.5)
    # Original pixel (center_u - 47.5 + j, center_v - 47.5 + i) is crop pixel (j, i).
    point = primesense.deproject([353.0 + 10, 153.0 + 20], 0.6)
    np.testing.assert_allclose(cropped.project(point), [10.0, 20.0], atol=1e-9)
    # Cropping a rendered image equals rendering with the cropped intrinsics.
    depth = np.random.default_rng(4).uniform(0.5, 1.0, (480, 640)).astype(np.float32)
    cloud = primesense.point_cloud(depth)
    np.testing.assert_allclose(cropped.project_to_image(cloud), depth[153:249, 353:449], rtol=1e-6)


def test_resize_scales_pixel_coordinates(primesense: CameraIntrinsics) -> None:
    half = primesense.resize(0.5)
    assert (half.width, half.height) == (320, 240)
    assert (half.fx, half.fy, half.skew) == (262.5, 262.5, 0.0)
    assert (half.cx, half.cy) == (159.5, 119.5)  # still the image center
    rng = np.random.default_rng(5)
    points = rng.uniform([-0.2, -0.2, 0.5], [0.2, 0.2, 1.0], (100, 3))
    # Pixel-center convention: u' = scale (u + 0.5) - 0.5.
    np.testing.assert_allclose(half.project(points), 0.5 * (primesense.project(points) + 0.5) - 0.5)
    assert primesense.resize(0.29).width == 186  # round, not truncate (0.29 * 640 = 185.6)
    with pytest.raises(IntrinsicsError, match="scale must be > 0"):
        primesense.resize(0.0)
    with pytest.raises(IntrinsicsError, match="empty"):
        primesense.resize(1e-4)
