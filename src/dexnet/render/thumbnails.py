"""Grasp-aligned thumbnails: one affine resampling per grasp, vectorized over grasps.

For a grasp with center pixel ``c`` and in-plane angle ``θ`` the thumbnail is the image
translated so that ``c`` lands on the thumbnail's center pixel ``(size // 2, size // 2)``,
rotated so that the direction ``(cos θ, sin θ)`` runs along the middle row towards +u, and
scaled from a ``crop_size`` crop to ``size`` pixels (DESIGN.md section 5: 96 → 32). In
thumbnail pixel ``q = (q_u, q_v)`` the source pixel is::

    p = c + s (q_u - m) (cos θ, sin θ) + s (q_v - m) (-sin θ, cos θ),   s = crop/size, m = size//2

(thumbnail +v is the axis turned by +90°, a proper rotation, so the image is not mirrored).
For suction grasps the approach direction goes along the middle column, towards +v.

Anti-aliasing: sampling a 3× downscale by plain bilinear interpolation aliases, so the
image is first box-filtered with a separable kernel of width ``s`` (weights = overlap of
each pixel with ``[-s/2, s/2]``; (1, 1, 1)/3 for s = 3), then sampled bilinearly at ``p``.
For an axis-aligned grasp at an integer pixel this is exactly the 3 × 3 area average of
the crop (area resize); at other angles the box filter is axis-aligned in the source.

Out-of-image samples take the value of the nearest edge pixel (edge replication: the table
or background depth continues). Missing pixels (0) are interpolated like any value, so
inpaint real images first (:func:`dexnet.render.inpaint_depth`).

The default implementation builds all sampling maps at once and calls ``cv2.remap``; a
pure-numpy bilinear gather (``method="numpy"``) is the reference.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import ConfigError, DepthImageError
from dexnet.render.config import ThumbnailConfig

__all__ = [
    "box_kernel",
    "extract_thumbnails",
    "grasp_thumbnails",
    "suction_thumbnails",
    "thumbnail_affines",
]

# cv2.remap needs output images below 32767 rows: split the stacked maps into chunks
_REMAP_MAX_ROWS = 32766


def thumbnail_affines(
    centers: ArrayLike, angles: ArrayLike, config: ThumbnailConfig | None = None
) -> NDArray[np.float64]:
    """(N, 2, 3) float64 maps from thumbnail pixel ``(q_u, q_v, 1)`` to source ``(u, v)``.

    Parameters
    ----------
    centers : (N, 2) float
        Grasp center pixels ``(u, v)``.
    angles : (N,) float
        In-plane angles, radians, direction put along the middle row.
    config : ThumbnailConfig, optional
        ``crop_size`` and ``size``.
    """
    config = config or ThumbnailConfig()
    c = np.asarray(centers, dtype=np.float64).reshape(-1, 2)
    theta = np.asarray(angles, dtype=np.float64).reshape(-1)
    s, m = config.scale, config.size // 2
    cos, sin = s * np.cos(theta), s * np.sin(theta)
    A = np.empty((len(c), 2, 3))
    A[:, 0, 0], A[:, 0, 1] = cos, -sin
    A[:, 1, 0], A[:, 1, 1] = sin, cos
    A[:, 0, 2] = c[:, 0] - m * (cos - sin)
    A[:, 1, 2] = c[:, 1] - m * (sin + cos)
    return A


def box_kernel(width: float) -> NDArray[np.float32]:
    """1-D box filter of (possibly fractional) ``width`` pixels, centered, summing to 1."""
    half = 0.5 * width
    reach = int(np.ceil(half - 0.5))
    offsets = np.arange(-reach, reach + 1)
    weights = np.clip(np.minimum(offsets + 0.5, half) - np.maximum(offsets - 0.5, -half), 0, 1)
    return (weights / weights.sum()).astype(np.float32)


def _prefilter(depth: NDArray[np.float32], scale: float) -> NDArray[np.float32]:
    if scale <= 1.0:
        return depth
    import cv2

    kernel = box_kernel(scale)
    return cv2.sepFilter2D(depth, cv2.CV_32F, kernel, kernel, borderType=cv2.BORDER_REPLICATE)


def _maps(affines: NDArray, size: int) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Source coordinates (N, size, size) float32 of every thumbnail pixel, u and v."""
    q = np.arange(size, dtype=np.float64)
    maps = []
    for row in (0, 1):  # separable: (term in q_u)[:, None, :] + (term in q_v)[:, :, None]
        along_u = (affines[:, row, 0, None] * q).astype(np.float32)
        along_v = (affines[:, row, 1, None] * q + affines[:, row, 2, None]).astype(np.float32)
        maps.append(along_u[:, None, :] + along_v[:, :, None])
    return maps[0], maps[1]


def _bilinear(image: NDArray[np.float32], u: NDArray, v: NDArray) -> NDArray[np.float32]:
    """Bilinear samples with edge replication (numpy reference)."""
    height, width = image.shape
    u = np.clip(u, 0, width - 1)
    v = np.clip(v, 0, height - 1)
    u0 = np.minimum(np.floor(u).astype(np.intp), max(width - 2, 0))
    v0 = np.minimum(np.floor(v).astype(np.intp), max(height - 2, 0))
    fu, fv = (u - u0).astype(np.float32), (v - v0).astype(np.float32)
    u1, v1 = np.minimum(u0 + 1, width - 1), np.minimum(v0 + 1, height - 1)
    top = image[v0, u0] + (image[v0, u1] - image[v0, u0]) * fu
    bottom = image[v1, u0] + (image[v1, u1] - image[v1, u0]) * fu
    return top + (bottom - top) * fv


def extract_thumbnails(
    depth: ArrayLike,
    centers: ArrayLike,
    angles: ArrayLike,
    config: ThumbnailConfig | None = None,
    method: str = "remap",
) -> NDArray[np.float32]:
    """Thumbnails of one depth image around many grasps.

    Parameters
    ----------
    depth : (H, W) float
        Depth image, meters, without missing pixels (see the module docstring).
    centers : (N, 2) float
        Center pixels ``(u, v)``.
    angles : (N,) float
        Radians; this direction runs along the middle row of the thumbnail, towards +u.
    config : ThumbnailConfig, optional
        Default crop 96, size 32.
    method : {"remap", "numpy"}
        ``cv2.remap`` on stacked maps (fast) or a numpy bilinear gather (reference).

    Returns
    -------
    (N, size, size) float32
        Depth, meters; thumbnail pixel ``(q_u, q_v)`` = (column, row), see the module
        docstring.

    Raises
    ------
    DepthImageError
        If ``depth`` is not a float (H, W) image.
    ConfigError
        If ``method`` is not ``"remap"`` or ``"numpy"``.
    """
    config = config or ThumbnailConfig()
    image = np.asarray(depth)
    if image.ndim != 2 or not np.issubdtype(image.dtype, np.floating):
        raise DepthImageError(
            f"depth must be a float (H, W) image, got {image.dtype} {image.shape}"
        )
    image = _prefilter(np.ascontiguousarray(image, dtype=np.float32), config.scale)
    u, v = _maps(thumbnail_affines(centers, angles, config), config.size)
    n, size = len(u), config.size
    if method == "numpy":
        return _bilinear(image, u, v)
    if method != "remap":
        raise ConfigError(f"unknown thumbnail method {method!r}; use 'remap' or 'numpy'")
    import cv2

    out = np.empty((n, size, size), dtype=np.float32)
    chunk = max(1, _REMAP_MAX_ROWS // size)
    for start in range(0, n, chunk):
        stop = min(n, start + chunk)
        rows = (stop - start) * size
        out[start:stop] = cv2.remap(
            image, u[start:stop].reshape(rows, size), v[start:stop].reshape(rows, size),
            cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE,
        ).reshape(stop - start, size, size)  # fmt: skip
    return out


def grasp_thumbnails(depth: ArrayLike, grasps, config: ThumbnailConfig | None = None,
                     method: str = "remap") -> NDArray[np.float32]:  # fmt: skip
    """(N, size, size) thumbnails of parallel-jaw image grasps, axis along the middle row.

    Parameters
    ----------
    depth : (H, W) float
        Depth image, camera-frame z in meters, without missing pixels.
    grasps : ImageGraspBatch
        Its ``centers`` (N, 2) pixels ``(u, v)`` and ``angles`` (N,) radians are used.
    config : ThumbnailConfig, optional
        Default crop 96, size 32.
    method : {"remap", "numpy"}
        See :func:`extract_thumbnails`.

    Returns
    -------
    (N, size, size) float32
        Depth, meters, the grasp axis running along the middle row towards +u.

    Raises
    ------
    DepthImageError, ConfigError
        As :func:`extract_thumbnails`.
    """
    return extract_thumbnails(depth, grasps.centers, grasps.angles, config, method)


def suction_thumbnails(depth: ArrayLike, grasps, config: ThumbnailConfig | None = None,
                       method: str = "remap") -> NDArray[np.float32]:  # fmt: skip
    """(N, size, size) thumbnails of suction image grasps, approach along the middle column.

    The approach direction ``angle`` goes to thumbnail +v, i.e. the middle row holds the
    direction ``angle - π/2``.

    Parameters
    ----------
    depth : (H, W) float
        Depth image, camera-frame z in meters, without missing pixels.
    grasps : ImageSuctionGraspBatch
        Its ``centers`` (N, 2) pixels ``(u, v)`` and ``angles`` (N,) radians (in-plane
        approach direction) are used.
    config : ThumbnailConfig, optional
        Default crop 96, size 32.
    method : {"remap", "numpy"}
        See :func:`extract_thumbnails`.

    Returns
    -------
    (N, size, size) float32
        Depth, meters, the projected approach running along the middle column towards +v.

    Raises
    ------
    DepthImageError, ConfigError
        As :func:`extract_thumbnails`.
    """
    return extract_thumbnails(depth, grasps.centers, grasps.angles - 0.5 * np.pi, config, method)
