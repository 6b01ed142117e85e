"""Training-time augmentation of thumbnail batches: centered flips and online depth noise.

Flips [4.2.3, 8.3.3]: centered flips about the grasp center pixel, with the flip sets of
:mod:`dexnet.render.thumbnail_flips` (a 180° rotation is both flips). Each sample draws one
element of the symmetry set uniformly.

Noise [4.2.3, orig gqcnn]: every sample's image *and* gripper depth are multiplied by the
same α ~ Gamma(k, θ) (the depth-proportional error of :mod:`dexnet.render.noise`), and a
``noise_rate`` fraction of samples also receives correlated Gaussian noise ε drawn by
:func:`dexnet.render.noise.sample_correlated_noise` at thumbnail resolution (the original
gqcnn upsamples white noise by a factor of 4 on the 32×32 thumbnails). Pixels ≤ 0 or
non-finite stay unchanged, as in :func:`dexnet.render.noise.add_noise`.

Every function takes a ``numpy.random.Generator``; the same generator state gives the same
batch.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dexnet.render.config import NoiseConfig
from dexnet.render.noise import sample_correlated_noise, sample_multiplicative_noise
from dexnet.render.thumbnail_flips import SYMMETRIES, centered_flip_index

__all__ = ["SYMMETRIES", "add_training_noise", "centered_flip_index", "random_flips"]


def random_flips(images: NDArray, rng: np.random.Generator, symmetries: str) -> NDArray:
    """Apply one random element of the symmetry set to each thumbnail.

    Parameters
    ----------
    images : (B, H, W) array
        Thumbnails, grasp center at ``(H // 2, W // 2)``.
    rng : numpy.random.Generator
    symmetries : {"all", "mirror", "none"}

    Returns
    -------
    (B, H, W) array, a new array (the input is not modified).
    """
    elements = SYMMETRIES[symmetries]
    batch, height, width = images.shape
    if len(elements) == 1:
        return images.copy()
    choice = rng.integers(0, len(elements), size=batch)
    flip_u = np.array([e[0] for e in elements])[choice]
    flip_v = np.array([e[1] for e in elements])[choice]
    cols = np.where(flip_u[:, None], centered_flip_index(width), np.arange(width))
    rows = np.where(flip_v[:, None], centered_flip_index(height), np.arange(height))
    return images[np.arange(batch)[:, None, None], rows[:, :, None], cols[:, None, :]]


def add_training_noise(
    images: NDArray[np.float32],
    depths: NDArray[np.float32],
    rng: np.random.Generator,
    config: NoiseConfig,
    rate: float,
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Noisy copies of a batch: α on image and gripper depth, ε on a ``rate`` fraction.

    Parameters
    ----------
    images : (B, H, W) float32
        Thumbnails, meters.
    depths : (B,) float32
        Gripper depths, meters.
    rng : numpy.random.Generator
        Draw order: α (if multiplicative), which samples get ε, then ε.
    config : NoiseConfig
        ``grid_spacing`` in thumbnail pixels.
    rate : float
        Probability that a sample receives ε.

    Returns
    -------
    images : (B, H, W) float32
    depths : (B,) float32
    """
    batch = len(images)
    valid = np.isfinite(images) & (images > 0)
    noisy = images.astype(np.float32, copy=True)
    depths = depths.astype(np.float32, copy=True)
    if config.multiplicative:
        alpha = np.asarray(sample_multiplicative_noise(rng, batch, config), np.float32)
        noisy *= alpha[:, None, None]
        depths *= alpha
    if config.additive and config.sigma > 0 and rate > 0:
        chosen = np.flatnonzero(rng.random(batch) < rate)
        if len(chosen):
            noisy[chosen] += sample_correlated_noise(rng, (len(chosen), *images.shape[1:]), config)
    return np.where(valid, noisy, images).astype(np.float32), depths
