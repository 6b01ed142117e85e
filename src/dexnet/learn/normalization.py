"""Input normalization statistics, computed from the training split and stored with a model.

As in the thesis (4.2.3) and the original gqcnn code, images are normalized by one mean and
one standard deviation over all pixels of the training thumbnails (a scalar, so the
fully-convolutional network can slide over any image), and each pose input (gripper depth,
approach angle) by its own mean and standard deviation. Architectures with image input
'depth_sub' see each thumbnail minus its gripper depth; their image statistics are those of
the differences (``subtract_grasp_depth``). A standard deviation below
:data:`MIN_STD` (a constant input, e.g. every approach angle 0) is stored as 1, so the input
becomes ``x - mean`` instead of dividing by ~0.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from pydantic import Field

from dexnet.config import DexnetModel
from dexnet.errors import DatasetError, ModelError

__all__ = ["MIN_STD", "Normalization", "check_finite", "compute_normalization"]

#: Standard deviations below this (meters or radians) are treated as a constant input.
#: 1e-6 is far below any real depth or angle spread and far above float32 round-off.
MIN_STD = 1e-6


class Normalization(DexnetModel):
    """Means and standard deviations of the network inputs (training split)."""

    image_mean: float = Field(description="Mean thumbnail depth, meters.")
    image_std: float = Field(gt=0, description="Standard deviation of thumbnail depth, m.")
    pose_mean: tuple[float, ...] = Field(description="Per pose input (depth m, angle rad).")
    pose_std: tuple[float, ...] = Field(description="Per pose input, > 0.")
    pose_inputs: tuple[str, ...] = Field(description="Dataset fields of the pose inputs.")
    num_rows: int = Field(0, ge=0, description="Training rows the statistics come from.")
    subtract_grasp_depth: bool = Field(
        False, description="Images are thumbnail depth minus gripper depth before normalizing."
    )

    def images(self, images: NDArray, grasp_depths: NDArray | None = None) -> NDArray[np.float32]:
        """``(images [- grasp_depths] - image_mean) / image_std`` as float32.

        Parameters
        ----------
        images : (N, ...) float
            Thumbnails (or canvases), meters.
        grasp_depths : (N,) float, optional
            Gripper depths, meters; required when ``subtract_grasp_depth``.

        Returns
        -------
        (N, ...) float32
            Normalized images, same shape as ``images`` (dimensionless).

        Raises
        ------
        ModelError
            If ``subtract_grasp_depth`` and ``grasp_depths`` is None.
        """
        mean, std = np.float32(self.image_mean), np.float32(self.image_std)
        x = np.asarray(images, dtype=np.float32)
        if self.subtract_grasp_depth:
            if grasp_depths is None:
                raise ModelError(
                    "this normalization subtracts the gripper depth (subtract_grasp_depth=True): "
                    "pass grasp_depths"
                )
            depths = np.asarray(grasp_depths, dtype=np.float32).reshape(-1)
            x = x - depths.reshape((len(depths),) + (1,) * (x.ndim - 1))
        return (x - mean) / std

    def poses(self, poses: NDArray) -> NDArray[np.float32]:
        """Normalized poses ``(N, P)`` float32 from raw ``(N, P)``."""
        mean = np.asarray(self.pose_mean, dtype=np.float32)
        std = np.asarray(self.pose_std, dtype=np.float32)
        return (np.asarray(poses, dtype=np.float32) - mean) / std


class _Moments:
    """Streaming mean and variance (Chan et al. parallel combination, float64)."""

    def __init__(self, width: int):
        self.count = 0
        self.mean = np.zeros(width)
        self.m2 = np.zeros(width)

    def add(self, values: NDArray) -> None:
        values = np.asarray(values, dtype=np.float64).reshape(len(values), -1)
        n = values.shape[0] * 1.0
        if n == 0:
            return
        mean = values.mean(axis=0)
        m2 = ((values - mean) ** 2).sum(axis=0)
        total = self.count + n
        delta = mean - self.mean
        self.mean = self.mean + delta * (n / total)
        self.m2 = self.m2 + m2 + delta**2 * (self.count * n / total)
        self.count = total

    def std(self) -> NDArray[np.float64]:
        std = np.sqrt(self.m2 / max(self.count, 1))
        return np.where(std < MIN_STD, 1.0, std)


def _check_finite(name: str, values: NDArray, first_row: int, where: str) -> None:
    bad = ~np.isfinite(values.reshape(len(values), -1)).all(axis=1)
    if bad.any():
        rows = first_row + np.flatnonzero(bad)
        raise DatasetError(
            f"{where}: field {name!r} holds NaN or infinite values in {int(bad.sum())} rows "
            f"(first: rows {rows[:5].tolist()} of the split); repair or drop them before training"
        )


def _chunks(dataset, indices: NDArray, budget_values: int = 1 << 22):
    """Sorted index chunks whose thumbnails hold about ``budget_values`` pixels."""
    pixels = int(np.prod(dataset.schema["depth_images"].shape))
    step = max(1, budget_values // max(pixels, 1))
    for start in range(0, len(indices), step):
        yield start, indices[start : start + step]


def check_finite(dataset, indices: NDArray, fields: tuple[str, ...]) -> None:
    """Raise :class:`DatasetError` if any of ``fields`` is NaN or infinite in ``indices``.

    Parameters
    ----------
    dataset : TrainingDataset
        Read in sorted chunks of about 4 M thumbnail pixels.
    indices : (n,) int64
        Rows to check (any order).
    fields : tuple of str
        Dataset fields, e.g. ``("depth_images", "grasp_depths")``.

    Raises
    ------
    DatasetError
        Naming the first field with a non-finite value, how many rows of its chunk hold
        one and up to five of them (positions in the sorted ``indices``).
    """
    indices = np.sort(np.asarray(indices, dtype=np.int64))
    for start, rows in _chunks(dataset, indices):
        for name in fields:
            _check_finite(name, dataset.read(name, rows), start, str(dataset.root))


def compute_normalization(
    dataset, indices: NDArray, pose_inputs: tuple[str, ...], subtract_grasp_depth: bool = False
) -> Normalization:
    """Statistics of ``depth_images`` and the pose fields over ``indices``; checks finiteness.

    Parameters
    ----------
    dataset : TrainingDataset
    indices : (n,) int64
        Training rows (any order); read in sorted chunks of about 4 M pixels.
    pose_inputs : tuple of str
        Pose fields, e.g. ``("grasp_depths", "approach_angles")``.
    subtract_grasp_depth : bool
        Image statistics of thumbnail minus ``grasp_depths`` (image input 'depth_sub').

    Raises
    ------
    DatasetError
        No rows, or a non-finite value in any input field (naming the field and rows).
    """
    indices = np.sort(np.asarray(indices, dtype=np.int64))
    if len(indices) == 0:
        raise DatasetError(f"{dataset.root}: no training rows to compute statistics from")
    image, pose = _Moments(1), _Moments(len(pose_inputs))
    for start, rows in _chunks(dataset, indices):
        images = dataset.read("depth_images", rows)
        _check_finite("depth_images", images, start, str(dataset.root))
        if subtract_grasp_depth:
            depths = dataset.read("grasp_depths", rows).astype(np.float64)
            images = images - depths.reshape((len(depths),) + (1,) * (images.ndim - 1))
        image.add(images.reshape(-1, 1))
        columns = []
        for name in pose_inputs:
            values = dataset.read(name, rows)
            _check_finite(name, values, start, str(dataset.root))
            columns.append(values.astype(np.float64))
        pose.add(np.stack(columns, axis=1))
    return Normalization(
        image_mean=float(image.mean[0]),
        image_std=float(image.std()[0]),
        pose_mean=tuple(float(v) for v in pose.mean),
        pose_std=tuple(float(v) for v in pose.std()),
        pose_inputs=tuple(pose_inputs),
        num_rows=len(indices),
        subtract_grasp_depth=subtract_grasp_depth,
    )
