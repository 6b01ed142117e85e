import numpy as np
import pytest
import torch
from learn_helpers import blob_image, random_model

from dexnet.learn import FullyConvolutionalGQCNN
from dexnet.render.thumbnails import extract_thumbnails


@pytest.mark.parametrize(
    "name", ["fc-gqcnn-4.0-pj-32", "fc-gqcnn-4.0-suction-32", "fc-gqcnn-4.0-pj-32-wide"]
)
def test_fully_convolutional_equals_per_thumbnail_on_every_window(name):
    """'valid' padding: each output cell is the network on the corresponding window."""
    model = random_model(name)
    net, arch = model.network, model.config.architecture
    fc = FullyConvolutionalGQCNN(net)
    gen = torch.Generator().manual_seed(3)
    image = torch.randn(2, 1, 57, 61, generator=gen)  # not a multiple of the stride
    poses = torch.randn(3, arch.pose_size, generator=gen)
    with torch.no_grad():
        out = fc(image, poses)
        rows, cols = fc.output_size(57), fc.output_size(61)
        assert out.shape == (2, 3, 2, rows, cols)
        s, size = arch.stride, arch.input_size
        windows = torch.stack(
            [
                image[b, :, i * s : i * s + size, j * s : j * s + size]
                for b in range(2)
                for i in range(rows)
                for j in range(cols)
            ]
        )
        for d in range(3):
            reference = net(windows, poses[d].expand(len(windows), -1))
            got = out[:, d].permute(0, 2, 3, 1).reshape(-1, 2)
            torch.testing.assert_close(got, reference, rtol=1e-4, atol=1e-4)


@pytest.mark.parametrize("name", ["gqcnn-4.0-pj-32", "gqcnn-4.0-suction", "gqcnn-3.0"])
def test_fully_convolutional_on_one_thumbnail_equals_the_network(name):
    """'same' padding: exact on a thumbnail-size input (the fc → conv conversion)."""
    model = random_model(name)
    arch = model.config.architecture
    gen = torch.Generator().manual_seed(4)
    images = torch.randn(4, 1, arch.input_size, arch.input_size, generator=gen)
    poses = torch.randn(4, arch.pose_size, generator=gen)
    with torch.no_grad():
        reference = model.network(images, poses)
        out = FullyConvolutionalGQCNN(model.network)(images, poses)  # (4, 4, 2, 1, 1)
    got = out[torch.arange(4), torch.arange(4), :, 0, 0]
    torch.testing.assert_close(got, reference, rtol=1e-4, atol=1e-4)


@pytest.mark.parametrize(
    "name",
    [
        "fc-gqcnn-4.0-pj-32",
        "fc-gqcnn-4.0-suction-32",
        "fc-gqcnn-4.0-pj-32-sub",
        "fc-gqcnn-4.0-pj-32-wide-sub",
    ],
)
def test_predict_image_equals_predict_on_extracted_thumbnails(name):
    rng = np.random.default_rng(0)
    model = random_model(name, seed=2)
    depth = blob_image(rng)
    depths = np.array([0.66, 0.69], np.float32)
    q = model.predict_image(depth, depths, num_angles=4, approach_angle=0.3)
    grid = model.image_grid(depth.shape, 4)
    assert q.shape == (4, 2, *grid.centers.shape[1:3]) and q.dtype == np.float64
    pooled = 2 if name.endswith(("-wide", "-wide-sub")) else 4  # product of the pool strides
    assert np.isclose(grid.stride, pooled * 96 / 32)  # thumbnail px × crop / input size
    suction = model.config.gripper == "suction"
    assert np.isclose(grid.angles[-1], (2 * np.pi if suction else np.pi) * 3 / 4)
    for a in range(4):
        centers = grid.centers[a].reshape(-1, 2)
        angle = grid.angles[a] - (np.pi / 2 if suction else 0.0)
        thumbs = extract_thumbnails(
            depth, centers, np.full(len(centers), angle), model.config.thumbnail_config()
        )
        for d, value in enumerate(depths):
            angles = np.full(len(centers), 0.3) if suction else None
            expected = model.predict(thumbs, np.full(len(centers), value), angles)
            # cv2.remap quantizes interpolation weights to 1/32 px: tiny differences remain
            np.testing.assert_allclose(q[a, d].reshape(-1), expected, atol=1e-4)


def test_grid_centers_rotate_about_the_image_center():
    model = random_model("gqcnn-4.0-pj-32")
    grid = model.image_grid((100, 140), num_angles=2)  # 0 and 90°
    center = np.array([(140 - 1) / 2, (100 - 1) / 2])
    r0, r90 = grid.centers[0] - center, grid.centers[1] - center
    np.testing.assert_allclose(r90[..., 0], -r0[..., 1], atol=1e-9)  # rotated by +90°
    np.testing.assert_allclose(r90[..., 1], r0[..., 0], atol=1e-9)
    np.testing.assert_allclose(np.diff(grid.centers[0, 0, :, 0]), 12.0)
