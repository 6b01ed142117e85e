"""Depth sensor noise, ``y = α ŷ + ε`` [thesis 4.1.1, 4.2.3, 5.3.5].

- α ~ Gamma(shape k, scale θ), one draw per image (k = 1000, θ = 0.001: mean 1, standard
  deviation √k θ ≈ 0.032): depth-proportional error.
- ε: zero-mean, spatially correlated Gaussian noise, σ = 0.005 m. The thesis states a
  Gaussian process with bandwidth ℓ = √2 px and approximates it, as the original gqcnn code
  does, by upsampling white noise. Exactly: i.i.d. N(0, 1) samples sit on a grid with
  ``grid_spacing`` pixels between samples (gqcnn's ``gp_rescale_factor`` = 4), padded by
  one sample on each side; every pixel interpolates them with the separable Catmull-Rom
  cubic kernel (the bicubic upsampling of gqcnn), and each interpolated value is divided by
  the L2 norm of its interpolation weights and multiplied by σ. The division makes the
  marginal standard deviation exactly σ at every pixel (plain bicubic upsampling shrinks it
  by a position-dependent factor between about 0.7 and 1). With the default 4 px spacing
  the correlation between neighbouring pixels is about 0.91, 0.70 at 2 px, 0.18 at 4 px,
  slightly negative (-0.05) at 8 px and exactly 0 from 16 px (4 grid spacings) on.

Noise is applied only where the depth is valid (finite and > 0); missing pixels stay
missing. Every function takes a ``numpy.random.Generator``: same seed, same image.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import DepthImageError
from dexnet.render.config import NoiseConfig

__all__ = ["add_noise", "sample_correlated_noise", "sample_multiplicative_noise"]


def _cubic_weights(t: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n, 4) Catmull-Rom weights of the samples at offsets -1, 0, 1, 2 for fractions t."""
    t = t[:, None]
    t2, t3 = t * t, t * t * t
    return np.concatenate(
        [
            -0.5 * t3 + t2 - 0.5 * t,
            1.5 * t3 - 2.5 * t2 + 1.0,
            -1.5 * t3 + 2.0 * t2 + 0.5 * t,
            0.5 * t3 - 0.5 * t2,
        ],
        axis=1,
    )


def _interpolation(n_out: int, spacing: float) -> tuple[NDArray[np.intp], NDArray, int]:
    """Sample indices (n_out, 4), unit-norm weights (n_out, 4) and the coarse grid size."""
    position = np.arange(n_out) / spacing + 1.0  # coarse coordinate; sample k at pixel (k-1)s
    base = np.floor(position).astype(np.intp)
    weights = _cubic_weights(position - base)
    weights /= np.linalg.norm(weights, axis=1, keepdims=True)
    n_in = int(base[-1]) + 3
    return base[:, None] + np.arange(-1, 3), weights.astype(np.float32), n_in


def sample_multiplicative_noise(
    rng: np.random.Generator, size: int | tuple[int, ...] | None = None,
    config: NoiseConfig | None = None,
) -> NDArray[np.float64] | float:  # fmt: skip
    """Draw α ~ Gamma(config.gamma_shape, config.gamma_scale); shape ``size``.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness.
    size : int or tuple of int, optional
        Output shape (e.g. one α per image of a batch); None draws a single value.
    config : NoiseConfig, optional
        ``gamma_shape`` k and ``gamma_scale`` θ; thesis values (mean k θ = 1) by default.

    Returns
    -------
    float or float64 array of shape ``size``
        Dimensionless multiplicative factors for depth.
    """
    config = config or NoiseConfig()
    return rng.gamma(config.gamma_shape, config.gamma_scale, size=size)


def sample_correlated_noise(
    rng: np.random.Generator, shape: tuple[int, ...], config: NoiseConfig | None = None
) -> NDArray[np.float32]:
    """Draw ε: correlated zero-mean Gaussian noise images (see the module docstring).

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness.
    shape : (height, width) or (n, height, width)
        Output shape, pixels.
    config : NoiseConfig, optional
        ``sigma`` (meters) and ``grid_spacing`` (pixels).

    Returns
    -------
    float32 array of ``shape``, meters; marginal standard deviation exactly ``sigma``.
    """
    config = config or NoiseConfig()
    *batch, height, width = shape
    rows, row_w, n_rows = _interpolation(height, config.grid_spacing)
    cols, col_w, n_cols = _interpolation(width, config.grid_spacing)
    white = rng.standard_normal((*batch, n_rows, n_cols), dtype=np.float32)
    along_rows = np.einsum("...rkc,rk->...rc", white[..., rows, :], row_w)
    noise = np.einsum("...rck,ck->...rc", along_rows[..., cols], col_w)
    return (np.float32(config.sigma) * noise).astype(np.float32)


def add_noise(
    depth: ArrayLike, rng: np.random.Generator, config: NoiseConfig | None = None
) -> NDArray[np.float32]:
    """Noisy copy ``α ŷ + ε`` of one depth image or a batch.

    Parameters
    ----------
    depth : (height, width) or (n, height, width) float
        Depth images ŷ, meters; 0 or NaN = missing (left unchanged).
    rng : numpy.random.Generator
        One α per image is drawn first, then ε.
    config : NoiseConfig, optional
        Thesis values by default; ``multiplicative`` / ``additive`` switch the terms off.

    Returns
    -------
    float32 array, same shape as ``depth``.

    Raises
    ------
    DepthImageError
        If ``depth`` is not a floating (n,) height × width array.
    """
    config = config or NoiseConfig()
    image = np.asarray(depth)
    if image.ndim not in (2, 3) or not np.issubdtype(image.dtype, np.floating):
        raise DepthImageError(
            f"depth must be a float (height, width) or (n, height, width) array in meters, "
            f"got dtype {image.dtype} and shape {image.shape}"
        )
    image = image.astype(np.float32)
    batch = image.shape[:-2]
    valid = np.isfinite(image) & (image > 0)
    if config.multiplicative:
        alpha = np.asarray(sample_multiplicative_noise(rng, batch or None, config), np.float32)
        image = image * alpha.reshape(batch + (1, 1)) if batch else image * alpha
    if config.additive and config.sigma > 0 and not math.isclose(config.sigma, 0.0):
        image = image + sample_correlated_noise(rng, image.shape, config)
    return np.where(valid, image, np.asarray(depth, dtype=np.float32))
