"""A trained GQ-CNN: architecture + normalization + weights, with numpy-in/numpy-out scoring.

:meth:`GQCNN.predict` scores grasp-aligned thumbnails (the planning policies' call);
:meth:`GQCNN.predict_image` scores every grasp center on a grid of a whole depth image for
``A`` in-plane angles and ``D`` gripper depths at once, with the same weights
(fully-convolutional evaluation, :mod:`dexnet.learn.network`).

Angles in :meth:`predict_image` come from *rotated inputs*, not an angular output head: for
angle θ the depth image is resampled, with the same crop-to-input scale and anti-aliasing
as :func:`dexnet.render.thumbnails.extract_thumbnails`, onto a square canvas rotated so that
θ runs along +u (parallel jaw: the grasp axis; suction: the projected approach direction runs
along +v, as in :func:`~dexnet.render.thumbnails.suction_thumbnails`). The network then
slides over the canvas with stride ``architecture.stride`` thumbnail pixels, i.e.
``stride · crop_size / input_size`` image pixels. Cell ``(i, j)`` of angle ``a`` scores
the grasp whose center is :attr:`FCGrid.centers` ``[a, i, j]`` in image pixels, so the
centers differ between angles; cells whose center is outside the image see edge-replicated
depth and should be masked by the caller.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import torch
from numpy.typing import ArrayLike, NDArray
from pydantic import model_validator

from dexnet.config import DexnetModel
from dexnet.errors import DepthImageError, ModelError
from dexnet.gqcnn_inputs import checked_thumbnails, pose_inputs
from dexnet.learn.architectures import ArchitectureConfig
from dexnet.learn.network import FullyConvolutionalGQCNN, GQCNNNetwork
from dexnet.learn.normalization import Normalization
from dexnet.render.config import ThumbnailConfig
from dexnet.render.thumbnails import extract_thumbnails

__all__ = ["GQCNN", "FCGrid", "ModelConfig", "ModelError"]

#: Activation budget (float32 values) of one fully-convolutional chunk: 64 M values = 256 MB.
FC_CHUNK_VALUES = 1 << 26
#: Pixels per predict() batch: 1 M thumbnail pixels (1024 at 32×32, 113 at 96×96).
PREDICT_BATCH_PIXELS = 1 << 20
#: Canvas pixels per fully-convolutional batch (rotated canvases go through the convs together).
FC_CANVAS_PIXELS = 1 << 19


class ModelConfig(DexnetModel):
    """What a model needs to score inputs: its architecture and its input normalization."""

    architecture: ArchitectureConfig
    normalization: Normalization

    @model_validator(mode="after")
    def _inputs_agree(self) -> ModelConfig:
        subtract = self.architecture.image_input == "depth_sub"
        if self.normalization.subtract_grasp_depth != subtract:
            raise ValueError(
                f"architecture {self.architecture.name} has image input "
                f"{self.architecture.image_input!r} but its normalization "
                f"{'subtracts' if self.normalization.subtract_grasp_depth else 'does not subtract'}"
                " the gripper depth"
            )
        return self

    @property
    def name(self) -> str:
        """Architecture name, e.g. 'gqcnn-4.0-pj-32'."""
        return self.architecture.name

    @property
    def gripper(self) -> str:
        """'parallel_jaw' or 'suction'."""
        return self.architecture.gripper

    @property
    def input_size(self) -> int:
        """Thumbnail side the network takes, pixels."""
        return self.architecture.input_size

    @property
    def crop_size(self) -> int:
        """Source-image crop resized to input_size, pixels (ThumbnailConfig.crop_size)."""
        return self.architecture.crop_size

    @property
    def pose_inputs(self) -> tuple[str, ...]:
        """Pose input fields: ('grasp_depths',) or ('grasp_depths', 'approach_angles')."""
        return self.architecture.pose_inputs

    def thumbnail_config(self) -> ThumbnailConfig:
        """The thumbnail extraction this model expects."""
        return ThumbnailConfig(crop_size=self.crop_size, size=self.input_size)


@dataclass(frozen=True)
class FCGrid:
    """Where the cells of :meth:`GQCNN.predict_image` are.

    Attributes
    ----------
    angles : (A,) float64
        Grasp angles, radians from +u (parallel jaw: axis, in [0, π); suction: projected
        approach, in [0, 2π)).
    centers : (A, H', W', 2) float64
        Grasp center ``(u, v)`` of each cell, image pixels.
    stride : float
        Image pixels between neighbouring cells.
    canvas_size : int
        Side of each rotated canvas, thumbnail pixels.
    """

    angles: NDArray[np.float64]
    centers: NDArray[np.float64]
    stride: float
    canvas_size: int


class GQCNN:
    """A GQ-CNN ready to score grasps (CPU, ``torch.no_grad``, deterministic).

    Parameters
    ----------
    config : ModelConfig
    network : GQCNNNetwork, optional
        Trained weights; a freshly initialized network by default.
    metadata : dict, optional
        The model directory's config.json (training config, dataset fingerprint, ...).
    """

    def __init__(
        self, config: ModelConfig, network: GQCNNNetwork | None = None, metadata: dict | None = None
    ):
        self.config = config
        self.network = network if network is not None else GQCNNNetwork(config.architecture)
        self.network.eval()
        self.metadata = dict(metadata or {})
        self.path = None  # the model directory, when loaded from one

    def __repr__(self) -> str:
        return f"GQCNN({self.config.name}, {self.config.gripper}, {self.config.input_size} px)"

    @cached_property
    def fully_convolutional(self) -> FullyConvolutionalGQCNN:
        """The fully-convolutional module sharing this model's weights."""
        return FullyConvolutionalGQCNN(self.network)

    # ----------------------------------------------------------------- per thumbnail
    def _poses(self, n: int, grasp_depths: ArrayLike, approach_angles) -> NDArray[np.float32]:
        c = self.config
        poses = pose_inputs(n, grasp_depths, approach_angles, c.gripper, c.name)
        return c.normalization.poses(poses)

    def _checked_images(self, depth_images: ArrayLike) -> NDArray[np.float32]:
        """Raw ``(N, S, S)`` float32 thumbnails, meters, after shape and finiteness checks."""
        return checked_thumbnails(depth_images, self.config.input_size, self.config.name)

    def predict(
        self,
        depth_images: ArrayLike,
        grasp_depths: ArrayLike,
        approach_angles: ArrayLike | None = None,
        batch_size: int | None = None,
    ) -> NDArray[np.float64]:
        """Probability of success of each grasp.

        Parameters
        ----------
        depth_images : (N, S, S, 1) or (N, S, S) float32
            Grasp-aligned thumbnails, meters, S = ``config.input_size`` (extract with
            ``config.thumbnail_config()``).
        grasp_depths : (N,) float32
            Gripper depth along the optical axis, meters.
        approach_angles : (N,) float32, optional
            Suction only: angle between approach and optical axis, radians.
        batch_size : int, optional
            Thumbnails per forward pass (default: about 1 M pixels).

        Returns
        -------
        (N,) float64 in [0, 1].

        Raises
        ------
        DepthImageError
            Wrong thumbnail shape, or non-finite values.
        ModelError
            Pose inputs of the wrong length, missing or superfluous approach angles.
        """
        images = self._checked_images(depth_images)
        poses = self._poses(len(images), grasp_depths, approach_angles)
        images = self.config.normalization.images(images, grasp_depths)
        size = self.config.input_size
        batch = batch_size or max(1, PREDICT_BATCH_PIXELS // (size * size))
        out = np.empty(len(images), dtype=np.float64)
        with torch.inference_mode():
            for start in range(0, len(images), batch):
                x = torch.from_numpy(images[start : start + batch, None])
                x = x.contiguous(memory_format=torch.channels_last)
                p = torch.from_numpy(poses[start : start + batch])
                q = torch.softmax(self.network(x, p), dim=1)[:, 1]
                out[start : start + batch] = q.double().numpy()
        return out

    # ------------------------------------------------------------ fully convolutional
    def image_grid(self, image_shape: tuple[int, int], num_angles: int = 16) -> FCGrid:
        """Cell centers of :meth:`predict_image` for an image of ``(H, W)`` pixels.

        The canvas is square and covers the image's diagonal, so the grid is the same for
        every angle up to rotation about the image center and many cells lie outside the
        image (the caller masks them).

        Parameters
        ----------
        image_shape : (int, int)
            ``(H, W)`` of the depth image, pixels.
        num_angles : int
            A angle bins, uniform over [0, π) (parallel jaw) or [0, 2π) (suction).

        Returns
        -------
        FCGrid
            ``angles`` (A,) radians, ``centers`` (A, C, C, 2) image pixels ``(u, v)``,
            ``stride`` in image pixels and ``canvas_size`` in thumbnail pixels.
        """
        arch = self.config.architecture
        height, width = int(image_shape[0]), int(image_shape[1])
        scale = arch.crop_size / arch.input_size
        need = math.ceil(math.hypot(height, width) / scale) + arch.input_size
        quantum = arch.input_size // math.gcd(arch.crop_size, arch.input_size)
        size = need
        while size % quantum or (size - arch.input_size) % arch.stride:
            size += 1
        period = math.pi if arch.gripper == "parallel_jaw" else 2 * math.pi
        angles = period * np.arange(num_angles) / num_angles
        cells = (size - arch.input_size) // arch.stride + 1
        q = np.arange(cells) * arch.stride + arch.input_size // 2 - size // 2  # canvas offset
        canvas = self._canvas_angles(angles)
        cos, sin = np.cos(canvas)[:, None, None], np.sin(canvas)[:, None, None]
        du, dv = q[None, None, :], q[None, :, None]
        u = (width - 1) / 2 + scale * (du * cos - dv * sin)
        v = (height - 1) / 2 + scale * (du * sin + dv * cos)
        return FCGrid(angles, np.stack([u, v], axis=-1), arch.stride * scale, size)

    def _canvas_angles(self, angles: NDArray) -> NDArray:
        """Thumbnail-extraction angle per grasp angle (suction: approach goes to +v)."""
        return angles - 0.5 * np.pi if self.config.gripper == "suction" else angles

    def predict_image(
        self,
        depth: ArrayLike,
        grasp_depths: ArrayLike,
        num_angles: int = 16,
        approach_angle: float = 0.0,
    ) -> NDArray[np.float64]:
        """Probability of success on a grid of centers × angles × gripper depths.

        Parameters
        ----------
        depth : (H, W) float32
            Depth image, meters, without missing pixels (inpaint first).
        grasp_depths : (D,) float32
            Gripper depth bins, meters.
        num_angles : int
            A angle bins, uniform over [0, π) (parallel jaw) or [0, 2π) (suction).
        approach_angle : float
            Suction only: approach angle to the optical axis for every cell, radians.

        Returns
        -------
        (A, D, H', W') float64 in [0, 1]; cell centers in :meth:`image_grid`
        ``(depth.shape, num_angles).centers``.

        Notes
        -----
        Exactly the per-thumbnail network on each window for architectures with 'valid'
        padding; with 'same' padding a window's border sees neighbouring pixels instead of
        zeros (see :mod:`dexnet.learn.architectures`).
        """
        image = np.asarray(depth, dtype=np.float32)
        if image.ndim != 2 or not np.isfinite(image).all():
            raise DepthImageError(
                f"depth must be a finite (H, W) float image in meters, got shape {image.shape}"
            )
        depths = np.asarray(grasp_depths, dtype=np.float32).reshape(-1)
        angles_in = np.full(len(depths), approach_angle, np.float32)
        poses = self._poses(
            len(depths), depths, angles_in if self.config.gripper == "suction" else None
        )
        grid = self.image_grid(image.shape, num_angles)
        arch = self.config.architecture
        canvas_config = ThumbnailConfig(
            crop_size=round(grid.canvas_size * arch.crop_size / arch.input_size),
            size=grid.canvas_size,
        )
        canvas_angles = self._canvas_angles(grid.angles)
        center = np.array([[(image.shape[1] - 1) / 2, (image.shape[0] - 1) / 2]])
        canvases = extract_thumbnails(
            image, np.repeat(center, num_angles, axis=0), canvas_angles, canvas_config
        )
        cells = grid.centers.shape[1]
        per_angle = arch.merge_fc_size * cells * cells
        depth_chunk = max(1, FC_CHUNK_VALUES // per_angle)
        angle_chunk = max(1, FC_CANVAS_PIXELS // (grid.canvas_size * grid.canvas_size))
        out = np.empty((num_angles, len(depths), cells, cells), dtype=np.float64)
        fc = self.fully_convolutional
        w5, b5 = fc.network.fc5.weight, fc.network.fc5.bias[:, None, None]
        normalization = self.config.normalization
        # the image part is shared by every depth, unless the image is relative to the depth
        subtract = normalization.subtract_grasp_depth
        groups = [[d] for d in range(len(depths))] if subtract else [list(range(len(depths)))]
        with torch.inference_mode():
            pose_part = fc.pose_part(torch.from_numpy(poses))
            for group in groups:
                offsets = np.full(num_angles, depths[group[0]]) if subtract else None
                inputs = normalization.images(canvases, offsets)[:, None]  # (A, 1, S, S)
                for a0 in range(0, num_angles, angle_chunk):
                    x = torch.from_numpy(inputs[a0 : a0 + angle_chunk])
                    image_parts = fc.image_part(x.contiguous(memory_format=torch.channels_last))
                    for a, image_part in enumerate(image_parts, start=a0):
                        for d0 in range(0, len(group), depth_chunk):
                            chosen = group[d0 : d0 + depth_chunk]
                            merged = torch.relu(image_part[None] + pose_part[chosen, :, None, None])
                            logits = torch.einsum("dmhw,km->dkhw", merged, w5) + b5
                            out[a, chosen] = torch.softmax(logits, dim=1)[:, 1].double().numpy()
        return out
