"""Real-image preprocessing: units, shapes, masks, inpainting."""

from __future__ import annotations

import numpy as np
import pytest
from render_helpers import fixture_path

from dexnet.render import DepthImageError, as_depth_image, as_segmask, inpaint_depth, prepare_depth


def test_uint16_millimeters_and_shapes():
    raw = np.array([[700, 0], [1234, 65535]], dtype=np.uint16)[..., None]
    depth = as_depth_image(raw)
    assert depth.dtype == np.float32 and depth.shape == (2, 2)
    np.testing.assert_allclose(depth, [[0.7, 0.0], [1.234, 65.535]], rtol=1e-6)
    f = as_depth_image(np.array([[np.nan, -1.0], [np.inf, 0.5]]))
    np.testing.assert_array_equal(f, [[0, 0], [0, 0.5]])
    with pytest.raises(DepthImageError, match="millimeters"):
        as_depth_image(np.full((2, 2), 700.0))
    with pytest.raises(DepthImageError, match="shape"):
        as_depth_image(np.zeros((4, 4, 3)))
    with pytest.raises(DepthImageError, match="dtype"):
        as_depth_image(np.zeros((4, 4), dtype=np.int32))


def test_inpainting_fills_holes_of_a_plane():
    rows, cols = np.indices((120, 160))
    plane = (0.6 + 0.0005 * rows + 0.0002 * cols).astype(np.float32)
    holey = plane.copy()
    holey[40:60, 50:80] = 0
    holey[::7, ::5] = np.nan
    filled = inpaint_depth(holey)
    valid = np.isfinite(holey) & (holey > 0)
    assert np.all(filled > 0)
    np.testing.assert_array_equal(filled[valid], holey[valid])
    error = np.abs(filled - plane)[~valid]  # the plane changes 1.6 cm across the big hole
    assert error.max() < 0.01 and error.mean() < 0.002
    with pytest.raises(DepthImageError, match="no valid"):
        inpaint_depth(np.zeros((8, 8), np.float32))


@pytest.mark.parametrize("name", ["clutter/phoxi/depth_0.npy", "clutter/phoxi/depth_1.npy"])
def test_inpainting_real_images_stays_in_range(name):
    raw = np.load(fixture_path(f"depth/{name}"))
    depth = as_depth_image(raw)
    filled = inpaint_depth(depth)
    valid = depth[depth > 0]
    assert (depth == 0).mean() > 0.2 and np.all(filled > 0)
    assert filled.min() >= valid.min() and filled.max() <= valid.max()


def test_prepare_depth_with_fixture_mask():
    import matplotlib.image

    depth_path = fixture_path("depth/single_object/primesense/depth_0.npy")
    mask = matplotlib.image.imread(fixture_path("depth/single_object/primesense/segmask_0.png"))
    depth, segmask = prepare_depth(np.load(depth_path), segmask=mask)
    assert depth.shape == (480, 640) and segmask.dtype == bool and 0 < segmask.mean() < 0.5
    with pytest.raises(DepthImageError, match="differs"):
        as_segmask(np.ones((10, 10)), (480, 640))
