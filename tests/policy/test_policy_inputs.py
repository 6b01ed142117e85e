"""Decoding uploaded or on-disk images: npy, PNG, and refusing unsafe or corrupt data."""

from __future__ import annotations

import io
import pickle

import cv2
import numpy as np
import pytest

from dexnet.errors import CameraError, DepthImageError, IntrinsicsError
from dexnet.render.image_files import decode_image, parse_pose, read_image, read_intrinsics


def _npy(array) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()


def test_npy_and_16_bit_png_round_trip(tmp_path):
    depth = np.random.default_rng(0).uniform(0.5, 1.0, (48, 64)).astype(np.float32)
    np.testing.assert_array_equal(decode_image(_npy(depth)), depth)
    mm = (depth * 1000).astype(np.uint16)
    ok, png = cv2.imencode(".png", mm)
    assert ok
    decoded = decode_image(png.tobytes())
    assert decoded.dtype == np.uint16
    np.testing.assert_array_equal(decoded, mm)
    (tmp_path / "d.png").write_bytes(png.tobytes())
    np.testing.assert_array_equal(read_image(tmp_path / "d.png"), mm)


@pytest.mark.parametrize(
    ("data", "match"),
    [
        (b"", "empty"),
        (b"GIF89a....", "not a .npy or PNG"),
        (_npy(np.array([{"a": 1}], dtype=object)), "dtype"),
        (_npy(np.zeros(10)), "shape"),
        (_npy(np.zeros((5000, 5000), np.uint8))[:200], "pixels"),
        (_npy(np.zeros((10, 10), np.float32))[:-40], "truncated"),
        (b"\x89PNG\r\n\x1a\n" + b"\x00" * 10, "header"),
        (b"\x93NUMPY garbage", "valid .npy"),
    ],
)
def test_bad_image_bytes_are_refused(data, match):
    with pytest.raises(DepthImageError, match=match):
        decode_image(data)


def test_pickles_are_never_loaded():
    data = b"\x93NUMPY" + pickle.dumps([1, 2, 3])
    with pytest.raises(DepthImageError):
        decode_image(data)


def test_huge_png_header_is_refused_before_decoding():
    _, png = cv2.imencode(".png", np.zeros((4, 4), np.uint16))
    data = bytearray(png.tobytes())
    data[16:24] = (100000).to_bytes(4, "big") + (100000).to_bytes(4, "big")
    with pytest.raises(DepthImageError, match="pixels"):
        decode_image(bytes(data))


def test_intrinsics_and_pose_text():
    text = '{"_fx": 525, "_fy": 525, "_cx": 319.5, "_cy": 239.5, "_width": 640, "_height": 480}'
    assert read_intrinsics(text.encode()).fx == 525
    with pytest.raises(IntrinsicsError, match="missing key"):
        read_intrinsics(b'{"_fx": 1}')
    with pytest.raises(IntrinsicsError, match="UTF-8"):
        read_intrinsics(b"\xff\xfe")
    np.testing.assert_array_equal(parse_pose(str(np.eye(4).tolist())), np.eye(4))
    with pytest.raises(CameraError, match="16"):
        parse_pose("[1, 2, 3]")
    with pytest.raises(DepthImageError, match="cannot read"):
        read_image("/nonexistent/depth.npy")
