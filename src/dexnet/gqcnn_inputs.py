"""Checks of a GQ-CNN's inputs, shared by the torch model and the onnxruntime one.

Torch-free (numpy only), so :mod:`dexnet.onnx_gqcnn` can use it without importing
:mod:`dexnet.learn`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import DepthImageError, ModelError

__all__ = ["checked_thumbnails", "pose_inputs"]


def checked_thumbnails(depth_images: ArrayLike, size: int, model: str) -> NDArray[np.float32]:
    """``(N, size, size)`` float32 thumbnails, meters, after shape and finiteness checks.

    Parameters
    ----------
    depth_images : (N, size, size, 1) or (N, size, size) float
        Grasp-aligned thumbnails, meters.
    size : int
        The model's input side, pixels.
    model : str
        The model's name, for messages.

    Raises
    ------
    DepthImageError
        Wrong shape, or non-finite values (the message counts the bad thumbnails).
    """
    images = np.asarray(depth_images, dtype=np.float32)
    if images.ndim == 4 and images.shape[-1] == 1:
        images = images[..., 0]
    if images.ndim != 3 or images.shape[1:] != (size, size):
        raise DepthImageError(
            f"{model} takes depth_images of shape (N, {size}, {size}, 1) or "
            f"(N, {size}, {size}), got {images.shape}"
        )
    if not np.isfinite(images).all():
        bad = int((~np.isfinite(images.reshape(len(images), -1)).all(axis=1)).sum())
        raise DepthImageError(
            f"depth_images: {bad} thumbnails contain NaN or infinite "
            "values (inpaint missing depth first)"
        )
    return images


def pose_inputs(
    n: int, grasp_depths: ArrayLike, approach_angles: ArrayLike | None, gripper: str, model: str
) -> NDArray[np.float32]:
    """``(n, k)`` float32 raw pose inputs: grasp depth, plus the approach angle for suction.

    Parameters
    ----------
    n : int
        Number of thumbnails.
    grasp_depths : (n,) float
        Gripper depth along the optical axis, meters.
    approach_angles : (n,) float or None
        Suction only: angle between approach and optical axis, radians.
    gripper : str
        ``"suction"`` or a parallel-jaw gripper name.
    model : str
        The model's name, for messages.

    Raises
    ------
    ModelError
        Wrong lengths, missing or superfluous approach angles, non-finite values.
    """
    depths = np.asarray(grasp_depths, dtype=np.float32).reshape(-1)
    if len(depths) != n:
        raise ModelError(f"grasp_depths has {len(depths)} values for {n} images")
    columns = [depths]
    if gripper == "suction":
        if approach_angles is None:
            raise ModelError(f"{model} is a suction model: pass approach_angles")
        angles = np.asarray(approach_angles, dtype=np.float32).reshape(-1)
        if len(angles) != n:
            raise ModelError(f"approach_angles has {len(angles)} values for {n} images")
        columns.append(angles)
    elif approach_angles is not None:
        raise ModelError(f"{model} is a parallel-jaw model: it takes no approach_angles")
    poses = np.stack(columns, axis=1)
    if not np.isfinite(poses).all():
        raise ModelError("grasp_depths / approach_angles contain NaN or infinite values")
    return poses
