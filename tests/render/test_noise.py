"""Noise model: sample statistics of α and ε, seeding, missing pixels."""

from __future__ import annotations

import numpy as np
import pytest

from dexnet.render import NoiseConfig, add_noise, sample_correlated_noise


def test_multiplicative_noise_statistics():
    images = np.ones((4000, 4, 4), dtype=np.float32)
    noisy = add_noise(images, np.random.default_rng(0), NoiseConfig(additive=False))
    alpha = noisy[:, 0, 0].astype(np.float64)
    assert np.all(noisy == noisy[:, :1, :1])  # one α per image
    std = np.sqrt(1000.0) * 0.001  # Gamma(k, θ): mean kθ = 1, std √k θ
    assert alpha.mean() == pytest.approx(1.0, abs=4 * std / np.sqrt(4000))
    assert alpha.std() == pytest.approx(std, rel=0.05)


def test_correlated_noise_statistics():
    eps = sample_correlated_noise(np.random.default_rng(1), (40, 96, 128)).astype(np.float64)
    assert abs(eps.mean()) < 2e-4
    assert eps.std() == pytest.approx(0.005, rel=0.03)
    # marginal σ holds at every position relative to the coarse grid, not just on average
    phase_std = [eps[:, :, k::4].std() for k in range(4)]
    np.testing.assert_allclose(phase_std, 0.005, rtol=0.04)

    def correlation(lag):
        return np.mean(eps[:, :, lag:] * eps[:, :, :-lag]) / eps.var()

    assert correlation(1) > 0.85
    assert abs(correlation(16)) < 0.02


def test_same_seed_same_image_and_missing_pixels_stay_missing():
    depth = np.full((48, 64), 0.7, dtype=np.float32)
    depth[10:20, 5:9] = 0.0
    depth[0, 0] = np.nan
    a = add_noise(depth, np.random.default_rng(42))
    b = add_noise(depth, np.random.default_rng(42))
    c = add_noise(depth, np.random.default_rng(43))
    assert np.array_equal(a, b, equal_nan=True) and not np.array_equal(a, c, equal_nan=True)
    assert np.all(a[10:20, 5:9] == 0) and np.isnan(a[0, 0])
    valid = depth > 0
    assert np.all(a[valid] != depth[valid]) and a.dtype == np.float32


def test_noise_rejects_non_float_images():
    with pytest.raises(ValueError, match="float"):
        add_noise(np.ones((4, 4), dtype=np.uint16), np.random.default_rng())
