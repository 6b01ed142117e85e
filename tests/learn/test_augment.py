import numpy as np
import pytest

from dexnet.learn.augment import add_training_noise, centered_flip_index, random_flips
from dexnet.render.config import NoiseConfig


def test_centered_flip_keeps_the_grasp_center():
    for size in (32, 33, 96):
        index = centered_flip_index(size)
        m = size // 2
        assert index[m] == m
        interior = np.arange(1, size) if size % 2 == 0 else np.arange(size)
        np.testing.assert_array_equal(index[index[interior]], interior)  # an involution
    assert centered_flip_index(4).tolist() == [3, 3, 2, 1]  # u = 0 has no partner: edge


def test_random_flips_apply_the_symmetry_group():
    rng = np.random.default_rng(0)
    image = rng.random((1, 32, 32)).astype(np.float32)
    batch = np.repeat(image, 400, axis=0)
    out = random_flips(batch, rng, "all")
    flip = centered_flip_index(32)
    group = [image[0], image[0][:, flip], image[0][flip], image[0][flip][:, flip]]
    kinds = [next(k for k, g in enumerate(group) if np.array_equal(o, g)) for o in out]
    assert np.bincount(kinds).min() > 70  # each element about a quarter of the time
    assert np.all(out[:, 16, 16] == image[0, 16, 16])  # the center pixel never moves
    mirrored = random_flips(batch, np.random.default_rng(1), "mirror")
    assert {next(k for k, g in enumerate(group) if np.array_equal(o, g)) for o in mirrored} == {
        0,
        1,
    }
    np.testing.assert_array_equal(random_flips(batch, rng, "none"), batch)


def test_training_noise_is_seeded_and_consistent():
    images = np.full((200, 32, 32), 0.7, np.float32)
    images[:, :2] = 0.0  # missing pixels stay missing
    depths = np.full(200, 0.68, np.float32)
    config = NoiseConfig()
    a = add_training_noise(images, depths, np.random.default_rng(5), config, 0.5)
    b = add_training_noise(images, depths, np.random.default_rng(5), config, 0.5)
    np.testing.assert_array_equal(a[0], b[0])
    noisy, noisy_depths = a
    assert np.all(noisy[:, :2] == 0.0)
    alpha = noisy_depths / depths
    assert abs(alpha.std() - np.sqrt(1000) * 0.001) < 0.008  # Gamma(1000, 0.001)
    residual = noisy[:, 2:] - 0.7 * alpha[:, None, None]
    with_eps = np.abs(residual).max(axis=(1, 2)) > 1e-4
    assert 0.35 < with_eps.mean() < 0.65  # rate 0.5
    assert residual[with_eps].std() == pytest.approx(0.005, rel=0.1)
    plain = add_training_noise(
        images, depths, np.random.default_rng(5), NoiseConfig(multiplicative=False), 0.0
    )
    np.testing.assert_array_equal(plain[0], images)
