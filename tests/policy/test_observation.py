"""Observation.create: units, shapes, masks, poses, inpainting, and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from dexnet.errors import CameraError, DepthImageError, IntrinsicsError
from dexnet.geometry import CameraIntrinsics
from dexnet.policy import Observation

INTR = CameraIntrinsics(fx=525, fy=525, cx=31.5, cy=23.5, width=64, height=48)


def _depth():
    depth = np.full((48, 64), 0.7, np.float32)
    depth[15:30, 20:40] = 0.65
    return depth


def test_float_meters_pass_through():
    obs = Observation.create(_depth(), INTR)
    assert obs.depth.dtype == np.float32 and obs.shape == (48, 64)
    np.testing.assert_array_equal(obs.depth, _depth())
    assert obs.segmask is None and not obs.missing.any()


def test_uint16_millimeters_and_explicit_scales():
    mm = (_depth() * 1000).round().astype(np.uint16)
    np.testing.assert_allclose(Observation.create(mm, INTR).depth, _depth(), atol=1e-6)
    tenth_mm = (_depth() * 10000).round().astype(np.int32)
    obs = Observation.create(tenth_mm, INTR, depth_scale=1e-4)
    np.testing.assert_allclose(obs.depth, _depth(), atol=1e-6)
    np.testing.assert_allclose(Observation.create(_depth()[..., None], INTR).depth, _depth())


def test_missing_pixels_are_inpainted_and_remembered():
    depth = _depth()
    depth[5:8, 5:9] = 0
    depth[40, 50] = np.nan
    obs = Observation.create(depth, INTR)
    assert obs.missing.sum() == 13 and np.all(obs.depth > 0.6) and np.all(np.isfinite(obs.depth))


@pytest.mark.parametrize(
    ("depth", "kwargs", "error", "match"),
    [
        (np.zeros((48, 64, 3), np.float32), {}, DepthImageError, "shape"),
        (np.zeros((48, 64), np.uint8), {}, DepthImageError, "depth_scale"),
        (np.zeros((48, 64), bool), {}, DepthImageError, "dtype"),
        (np.zeros((48, 64), np.complex64), {}, DepthImageError, "dtype"),
        (np.zeros((48, 64), np.float32), {}, DepthImageError, "no valid pixel"),
        (np.full((48, 64), np.nan, np.float32), {}, DepthImageError, "no valid pixel"),
        (np.full((48, 64), 700.0, np.float32), {}, DepthImageError, "millimeters"),
        (np.full((40, 64), 0.7, np.float32), {}, IntrinsicsError, "shape"),
        (np.full((48, 64), 0.7, np.float32), {"depth_scale": -1.0}, DepthImageError, "scale"),
    ],
)
def test_bad_depth_images_are_refused_clearly(depth, kwargs, error, match):
    with pytest.raises(error, match=match):
        Observation.create(depth, INTR, **kwargs)


def test_bad_masks_poses_and_intrinsics():
    with pytest.raises(DepthImageError, match="differs"):
        Observation.create(_depth(), INTR, np.ones((10, 10), bool))
    with pytest.raises(DepthImageError, match="no pixel"):
        Observation.create(_depth(), INTR, np.zeros((48, 64), np.uint8))
    with pytest.raises(CameraError, match="rigid"):
        Observation.create(_depth(), INTR, T_world_camera=np.ones((4, 4)))
    with pytest.raises(IntrinsicsError, match="required"):
        Observation.create(_depth(), None)


def test_mask_centroid_object_mask_and_table_depths():
    mask = np.zeros((48, 64), np.uint8)
    mask[15:30, 20:40] = 255
    obs = Observation.create(_depth(), INTR, mask)
    np.testing.assert_allclose(obs.mask_centroid, [29.5, 22.0])
    unmasked = Observation.create(_depth(), INTR)
    np.testing.assert_array_equal(unmasked.object_mask, mask > 0)  # nearer than the table
    assert unmasked.table_depths([[0.0, 0.0]]) is None
    T = np.eye(4)
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])  # looking straight down from 0.7 m
    T[2, 3] = 0.7
    posed = Observation.create(_depth(), INTR, T_world_camera=T)
    np.testing.assert_allclose(posed.table_depths([[31.5, 23.5], [0.0, 0.0]]), 0.7)
