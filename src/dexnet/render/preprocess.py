"""Real depth images at the boundary: units, shapes, missing pixels, masks, inpainting.

Everything inside dexnet works on float32 meters of shape (height, width) with 0 marking a
missing pixel. :func:`as_depth_image` converts what sensors and files give (uint16
millimeters, (H, W, 1) arrays, NaN holes) into that form; :func:`inpaint_depth` fills the
holes like the original perception code (OpenCV inpainting of a downscaled copy, upscaled
bilinearly, written only into the missing pixels), but with the Navier-Stokes method by
default: Telea, which the original used, extrapolates gradients across large holes and
on the PhoXi fixture images (valid depths 0.31-1.54 m, 32% missing) returns values from
-1.65 to 3.3 m; Navier-Stokes stays within the valid range.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import DepthImageError

__all__ = ["as_depth_image", "as_segmask", "inpaint_depth", "missing_pixels", "prepare_depth"]

#: uint16 depth images are millimeters (Primesense, RealSense, PhoXi exports).
_MILLIMETERS = 0.001


def as_depth_image(image: ArrayLike, name: str = "depth image") -> NDArray[np.float32]:
    """Convert a sensor depth image to float32 meters, (height, width), 0 = missing.

    Parameters
    ----------
    image : (H, W) or (H, W, 1) array
        uint16 (millimeters; converted ×0.001) or float (meters). NaN, inf and values
        <= 0 are missing.
    name : str
        Used in error messages.

    Raises
    ------
    DepthImageError
        Wrong shape or dtype (e.g. an RGB image or integer meters).
    """
    array = np.asarray(image)
    if array.ndim == 3 and array.shape[2] == 1:
        array = array[..., 0]
    if array.ndim != 2:
        raise DepthImageError(f"{name}: expected shape (H, W) or (H, W, 1), got {array.shape}")
    if array.dtype == np.uint16:
        depth = array.astype(np.float32) * np.float32(_MILLIMETERS)
    elif np.issubdtype(array.dtype, np.floating):
        depth = array.astype(np.float32)
    else:
        raise DepthImageError(
            f"{name}: dtype {array.dtype} is neither uint16 millimeters nor float meters"
        )
    depth[~(np.isfinite(depth) & (depth > 0))] = 0.0
    if depth.size and np.nanmax(depth) > 100.0:
        raise DepthImageError(
            f"{name}: depths up to {np.nanmax(depth):.1f} look like millimeters stored as "
            "float; divide by 1000 (meters are expected)"
        )
    return depth


def missing_pixels(depth: ArrayLike) -> NDArray[np.bool_]:
    """(H, W) bool: pixels that are 0, negative or not finite."""
    d = np.asarray(depth)
    return ~(np.isfinite(d) & (d > 0))


def as_segmask(mask: ArrayLike, shape: tuple[int, int], name: str = "segmask") -> NDArray:
    """(H, W) bool from a bool, 0/1 or 0/255 mask (or (H, W, 1)); checks the shape.

    Parameters
    ----------
    mask : (H, W), (H, W, 1), (H, W, 3) or (H, W, 4) array
        Any numeric or bool dtype; pixels > 0 are in the mask. Of a multi-channel image
        only the first channel is used.
    shape : (int, int)
        ``(H, W)`` of the depth image the mask belongs to, pixels.
    name : str
        Used in error messages.

    Returns
    -------
    (H, W) bool
        True on the pixels of the mask, image pixel (row v, column u) order.

    Raises
    ------
    DepthImageError
        If the mask's shape differs from ``shape``.
    """
    array = np.asarray(mask)
    if array.ndim == 3 and array.shape[2] in (1, 3, 4):
        array = array[..., 0]
    if array.shape != tuple(shape):
        raise DepthImageError(f"{name}: shape {array.shape} differs from the depth image {shape}")
    return array > 0


def inpaint_depth(
    depth: ArrayLike, rescale_factor: float = 0.5, radius: float = 1.0, method: str = "ns"
) -> NDArray[np.float32]:
    """Fill missing pixels of a depth image (OpenCV inpainting).

    The image is downscaled by ``rescale_factor`` with nearest-neighbour sampling (so
    missing stays missing and no value is blended with a hole), inpainted with
    ``cv2.inpaint``, upscaled bilinearly, clipped to the range of the valid depths, and
    written into the missing pixels only; valid pixels are returned unchanged.

    Parameters
    ----------
    depth : (H, W) float
        Meters, 0/NaN = missing (see :func:`as_depth_image`).
    rescale_factor : float
        In (0, 1]; 0.5 as in the original perception code's default use.
    radius : float
        Inpainting neighbourhood radius, pixels of the downscaled image.
    method : {"ns", "telea"}
        OpenCV's Navier-Stokes (default) or Telea method (see the module docstring).

    Returns
    -------
    (H, W) float32 without missing pixels.

    Raises
    ------
    DepthImageError
        If every pixel is missing (nothing to inpaint from) or the factor is invalid.
    """
    import cv2

    image = as_depth_image(depth)
    holes = image == 0
    if not holes.any():
        return image
    if holes.all():
        raise DepthImageError("depth image has no valid pixel; cannot inpaint")
    if not 0 < rescale_factor <= 1:
        raise DepthImageError(f"rescale_factor must be in (0, 1], got {rescale_factor}")
    methods = {"ns": cv2.INPAINT_NS, "telea": cv2.INPAINT_TELEA}
    if method not in methods:
        raise DepthImageError(f"unknown inpainting method {method!r}; use 'ns' or 'telea'")
    height, width = image.shape
    small_size = (max(1, round(width * rescale_factor)), max(1, round(height * rescale_factor)))
    small = cv2.resize(image, small_size, interpolation=cv2.INTER_NEAREST)
    small_holes = (small == 0).astype(np.uint8)
    if small_holes.all():
        small = cv2.resize(image, small_size, interpolation=cv2.INTER_AREA)  # tiny valid set
        small_holes = (small == 0).astype(np.uint8)
    filled = cv2.inpaint(small, small_holes, radius, methods[method])
    filled = cv2.resize(filled, (width, height), interpolation=cv2.INTER_LINEAR)
    valid = image[~holes]
    out = image.copy()
    out[holes] = np.clip(filled[holes], valid.min(), valid.max())
    return out


def prepare_depth(
    image: ArrayLike, segmask: ArrayLike | None = None, inpaint: bool = True,
    rescale_factor: float = 0.5, method: str = "ns",
) -> tuple[NDArray[np.float32], NDArray[np.bool_] | None]:  # fmt: skip
    """Real image → float32 meters without holes, plus an optional boolean mask.

    Parameters
    ----------
    image : (H, W) or (H, W, 1) array
        Sensor depth: uint16 millimeters or float meters; 0, NaN, inf or <= 0 = missing
        (see :func:`as_depth_image`).
    segmask : array, optional
        Object mask, checked and converted by :func:`as_segmask`.
    inpaint : bool
        Fill missing pixels with :func:`inpaint_depth`; if False they stay 0.
    rescale_factor : float
        In (0, 1]; downscale factor of the inpainting (:func:`inpaint_depth`).
    method : {"ns", "telea"}
        OpenCV inpainting method (:func:`inpaint_depth`).

    Returns
    -------
    depth : (H, W) float32
        Camera-frame z, meters; inpainted if ``inpaint``, else 0 = missing.
    segmask : (H, W) bool or None
        None when no ``segmask`` is given.

    Raises
    ------
    DepthImageError
        Wrong shape or dtype of the image or the mask, float depths that look like
        millimeters, or (when inpainting) no valid pixel or an invalid ``rescale_factor``
        or ``method``.
    """
    depth = as_depth_image(image)
    mask = None if segmask is None else as_segmask(segmask, depth.shape)
    if inpaint:
        depth = inpaint_depth(depth, rescale_factor=rescale_factor, method=method)
    return depth, mask
