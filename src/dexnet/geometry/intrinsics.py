"""Pinhole camera intrinsics, compatible with the gqcnn/perception ``.intr`` JSON files.

Camera frame: OpenCV — x right, y down, z forward (optical axis); depth is camera-frame z,
meters. Pixel coordinates are ``(u, v) = (column, row)``, float, with the **center** of pixel
``[row, col]`` at ``(u, v) = (col, row)``; a point projects to pixel index
``floor(u + 0.5), floor(v + 0.5)``. So a 640×480 image centered on the optical axis has
``cx = 319.5, cy = 239.5``. The projection matrix is ``K = [[fx, skew, cx], [0, fy, cy],
[0, 0, 1]]``: ``u = fx x/z + skew y/z + cx`` and ``v = fy y/z + cy``.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections.abc import Mapping
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import DepthImageError, GeometryError, IntrinsicsError
from dexnet.geometry._validation import as_float_array

__all__ = ["CameraIntrinsics"]

_REQUIRED_KEYS = ("_fx", "_fy", "_cx", "_cy", "_width", "_height")


def _real(value: Any, key: str, source: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise IntrinsicsError(f"{source}: {key} must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise IntrinsicsError(f"{source}: {key} must be finite, got {value!r}")
    if positive and number <= 0.0:
        raise IntrinsicsError(f"{source}: {key} must be > 0 pixels, got {value!r}")
    return number


def _size(value: Any, key: str, source: str) -> int:
    number = _real(value, key, source)
    if not number.is_integer() or number < 1:
        raise IntrinsicsError(f"{source}: {key} must be a positive integer (pixels), got {value!r}")
    return int(number)


@dataclasses.dataclass(frozen=True, kw_only=True)
class CameraIntrinsics:
    """Intrinsic parameters of a pinhole camera (no distortion).

    Parameters
    ----------
    fx, fy : float
        Focal lengths, pixels; must be > 0.
    cx, cy : float
        Principal point (u = column, v = row), pixels, pixel-center convention of this module.
    width, height : int
        Image size, pixels.
    skew : float
        Axis skew, pixels (``K[0, 1]``); 0 for every real sensor we know.
    frame : str
        Name of the camera frame (``_frame`` in ``.intr`` files).

    Raises
    ------
    IntrinsicsError
        If a focal length is not positive, a value is not finite, or a size is not a
        positive integer.
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int
    skew: float = 0.0
    frame: str = "camera"

    def __post_init__(self) -> None:
        source = f"CameraIntrinsics(frame={self.frame!r})"
        for key in ("fx", "fy", "cx", "cy", "skew"):
            positive = key in ("fx", "fy")
            object.__setattr__(self, key, _real(getattr(self, key), key, source, positive=positive))
        for key in ("width", "height"):
            object.__setattr__(self, key, _size(getattr(self, key), key, source))
        if not isinstance(self.frame, str):
            raise IntrinsicsError(f"{source}: frame must be a string, got {self.frame!r}")

    # ------------------------------------------------------------------ matrices and I/O

    @property
    def K(self) -> NDArray[np.float64]:
        """(3, 3) float64: projection matrix ``[[fx, skew, cx], [0, fy, cy], [0, 0, 1]]``."""
        return np.array([[self.fx, self.skew, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def shape(self) -> tuple[int, int]:
        """``(height, width)``: the shape of this camera's images."""
        return (self.height, self.width)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "intrinsics") -> CameraIntrinsics:
        """Build from a gqcnn ``.intr`` dictionary.

        Parameters
        ----------
        data : mapping
            Keys ``_fx _fy _cx _cy _width _height`` (required), ``_skew`` (default 0.0),
            ``_frame`` (default ``"camera"``). ``_K`` (always 0 in the original files) and
            any other keys are ignored.
        source : str
            Where the data came from (a file name), used in error messages.

        Raises
        ------
        IntrinsicsError
            If a required key is missing or a value is invalid; the message names the
            source and the key.
        """
        if not isinstance(data, Mapping):
            raise IntrinsicsError(f"{source}: expected a JSON object, got {type(data).__name__}")
        missing = [key for key in _REQUIRED_KEYS if key not in data]
        if missing:
            raise IntrinsicsError(
                f"{source}: missing key(s) {', '.join(missing)}; an .intr file needs "
                f"{', '.join(_REQUIRED_KEYS)} (and optionally _skew, _frame)"
            )
        frame = data.get("_frame", "camera")
        if not isinstance(frame, str):
            raise IntrinsicsError(f"{source}: _frame must be a string, got {frame!r}")
        values = {
            key[1:]: _real(data[key], key, source, positive=key in ("_fx", "_fy"))
            for key in ("_fx", "_fy", "_cx", "_cy")
        }
        return cls(
            **values,
            skew=_real(data.get("_skew", 0.0), "_skew", source),
            width=_size(data["_width"], "_width", source),
            height=_size(data["_height"], "_height", source),
            frame=frame,
        )

    def to_dict(self) -> dict[str, Any]:
        """Return the gqcnn ``.intr`` dictionary, including ``"_K": 0`` for old readers."""
        return {
            "_fx": self.fx,
            "_fy": self.fy,
            "_cx": self.cx,
            "_cy": self.cy,
            "_skew": self.skew,
            "_width": self.width,
            "_height": self.height,
            "_frame": self.frame,
            "_K": 0,
        }

    @classmethod
    def from_json(cls, text: str, source: str = "intrinsics JSON") -> CameraIntrinsics:
        """Parse ``.intr`` JSON text.

        Parameters
        ----------
        text : str
            Contents of a gqcnn ``.intr`` file: a JSON object with the keys listed in
            :meth:`from_dict` (focal lengths and principal point in pixels, sizes in pixels).
        source : str
            Where the text came from (a file name), used in error messages.

        Returns
        -------
        CameraIntrinsics

        Raises
        ------
        IntrinsicsError
            If the text is not valid JSON or a key is missing or invalid.
        """
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise IntrinsicsError(f"{source}: not valid JSON ({error})") from error
        return cls.from_dict(data, source=source)

    def to_json(self) -> str:
        """Return ``.intr`` JSON text."""
        return json.dumps(self.to_dict(), indent=2)

    @classmethod
    def load(cls, path: str | PathLike[str]) -> CameraIntrinsics:
        """Read a gqcnn/perception ``.intr`` file.

        Raises
        ------
        IntrinsicsError
            If the file cannot be read or its contents are invalid (the message names the
            file and the offending key).
        """
        path = Path(path)
        try:
            text = path.read_text()
        except OSError as error:
            raise IntrinsicsError(f"cannot read intrinsics file {path}: {error}") from error
        return cls.from_json(text, source=str(path))

    def save(self, path: str | PathLike[str]) -> None:
        """Write a ``.intr`` file readable by gqcnn/perception and by :meth:`load`."""
        Path(path).write_text(self.to_json())

    # ------------------------------------------------------------------ derived intrinsics

    def crop(self, height: int, width: int, center_u: float, center_v: float) -> CameraIntrinsics:
        """Intrinsics of a ``height × width`` crop centered at pixel ``(center_u, center_v)``.

        As in perception's ``CameraIntrinsics.crop``: the crop center maps to the new image
        center, ``cx' = cx + (width - 1)/2 - center_u`` and ``cy' = cy + (height - 1)/2 -
        center_v``. Crop pixel ``[0, 0]`` is therefore original pixel coordinate
        ``(center_u - (width - 1)/2, center_v - (height - 1)/2)``; image cropping code
        must cut exactly that window (for even sizes pick a half-integer center).

        Parameters
        ----------
        height, width : int
            Crop size, pixels.
        center_u, center_v : float
            Crop center, original pixel coordinates (u = column, v = row).

        Returns
        -------
        CameraIntrinsics
            Same focal lengths, skew and frame; shifted principal point; new size.
        """
        source = f"crop of {self.frame!r}"
        height = _size(height, "height", source)
        width = _size(width, "width", source)
        return dataclasses.replace(
            self,
            cx=self.cx + 0.5 * (width - 1) - float(center_u),
            cy=self.cy + 0.5 * (height - 1) - float(center_v),
            width=width,
            height=height,
        )

    def resize(self, scale: float) -> CameraIntrinsics:
        """Intrinsics of the image resized by ``scale``.

        Focal lengths and skew scale by ``scale``; the principal point maps as a pixel
        coordinate with centers at integers, ``c' = scale (c + 0.5) - 0.5`` (identical to
        perception's formula). The new size is ``round(scale * size)``; perception
        truncates, which loses a pixel when the product is a hair below an integer.

        Raises
        ------
        IntrinsicsError
            If ``scale`` is not positive and finite, or the new image would be empty.
        """
        scale = float(scale)
        if not (math.isfinite(scale) and scale > 0.0):
            raise IntrinsicsError(f"resize of {self.frame!r}: scale must be > 0, got {scale}")
        width, height = round(scale * self.width), round(scale * self.height)
        if width < 1 or height < 1:
            raise IntrinsicsError(
                f"resize of {self.frame!r} by {scale} gives an empty {height}x{width} image"
            )
        return dataclasses.replace(
            self,
            fx=scale * self.fx,
            fy=scale * self.fy,
            skew=scale * self.skew,
            cx=scale * (self.cx + 0.5) - 0.5,
            cy=scale * (self.cy + 0.5) - 0.5,
            width=width,
            height=height,
        )

    # ------------------------------------------------------------------ projection

    def _uv(self, points: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Float pixel coordinates of (..., 3) points; z must be nonzero where used."""
        x, y, z = points[..., 0], points[..., 1], points[..., 2]
        safe_z = np.where(z > 0.0, z, 1.0)
        u = (self.fx * x + self.skew * y) / safe_z + self.cx
        v = self.fy * y / safe_z + self.cy
        return u, v, z

    def project(self, points: ArrayLike) -> NDArray[np.float64]:
        """Project camera-frame points to float pixel coordinates.

        Parameters
        ----------
        points : (..., 3) float
            Points in this camera's frame, meters, with z > 0.

        Returns
        -------
        (..., 2) float64
            ``(u, v)`` = (column, row) pixel coordinates; not limited to the image.

        Raises
        ------
        GeometryError
            If a point is not finite or has z <= 0 (behind or at the camera center).
        """
        p = as_float_array(points, "points", (3,))
        behind = p[..., 2] <= 0.0
        if np.any(behind):
            raise GeometryError(
                f"points (shape {p.shape}): {int(np.count_nonzero(behind))} have z <= 0 and "
                "cannot be projected; use project_to_pixels to mask them instead"
            )
        u, v, _ = self._uv(p)
        return np.stack([u, v], axis=-1)

    def project_to_pixels(self, points: ArrayLike) -> tuple[NDArray[np.int64], NDArray[np.bool_]]:
        """Project points to integer pixel indices and flag those that land in the image.

        Parameters
        ----------
        points : (..., 3) float
            Points in this camera's frame, meters.

        Returns
        -------
        pixels : (..., 2) int64
            ``(u, v)`` = (column, row) indices ``floor(u + 0.5), floor(v + 0.5)``; -1 where
            ``in_image`` is False.
        in_image : (...) bool
            True where the point has z > 0 and its pixel lies inside ``width × height``.
        """
        p = as_float_array(points, "points", (3,))
        u, v, z = self._uv(p)
        col, row = np.floor(u + 0.5), np.floor(v + 0.5)
        in_image = (z > 0.0) & (col >= 0) & (col < self.width) & (row >= 0) & (row < self.height)
        pixels = np.where(in_image[..., None], np.stack([col, row], axis=-1), -1.0)
        return pixels.astype(np.int64), in_image

    def deproject(self, pixels: ArrayLike, depths: ArrayLike) -> NDArray[np.float64]:
        """Back-project pixel coordinates with depths to camera-frame points.

        Parameters
        ----------
        pixels : (..., 2) float
            ``(u, v)`` = (column, row) pixel coordinates.
        depths : (...) float
            Camera-frame z of each point, meters; broadcast against the batch of ``pixels``.

        Returns
        -------
        (..., 3) float64
            Points in this camera's frame, meters: ``z K⁻¹ (u, v, 1)``.
        """
        uv = as_float_array(pixels, "pixels", (2,))
        z = as_float_array(depths, "depths")
        y_over_z = (uv[..., 1] - self.cy) / self.fy
        x_over_z = (uv[..., 0] - self.cx - self.skew * y_over_z) / self.fx
        x, y = np.broadcast_arrays(x_over_z * z, y_over_z * z)
        return np.stack([x, y, np.broadcast_to(z, x.shape)], axis=-1)

    def _check_depth_image(self, depth: ArrayLike) -> NDArray[np.float64]:
        array = np.asarray(depth)
        if array.shape != self.shape:
            raise IntrinsicsError(
                f"depth image has shape {array.shape} but intrinsics {self.frame!r} expect "
                f"(height, width) = {self.shape}"
            )
        if not np.issubdtype(array.dtype, np.floating):
            raise DepthImageError(
                f"depth image has dtype {array.dtype}; depth must be float meters (convert "
                "uint16 millimeters at load time: depth.astype(np.float32) / 1000)"
            )
        return array.astype(np.float64)

    def deproject_image(self, depth: ArrayLike) -> NDArray[np.float64]:
        """Back-project every pixel of a depth image.

        Parameters
        ----------
        depth : (height, width) float
            Depth image, camera-frame z in meters; 0, negative or non-finite = missing.

        Returns
        -------
        (height, width, 3) float64
            Camera-frame points, meters; NaN at missing pixels.

        Raises
        ------
        IntrinsicsError
            If the image shape differs from ``(height, width)``.
        DepthImageError
            If the image is not of a floating dtype.
        """
        z = self._check_depth_image(depth)
        valid = np.isfinite(z) & (z > 0.0)
        rows, cols = np.indices(self.shape, dtype=np.float64)
        points = self.deproject(np.stack([cols, rows], axis=-1), np.where(valid, z, 0.0))
        points[~valid] = np.nan
        return points

    def point_cloud(self, depth: ArrayLike) -> NDArray[np.float64]:
        """Camera-frame points of the valid pixels of a depth image, in row-major order.

        Parameters
        ----------
        depth : (height, width) float
            Depth image, meters; 0, negative or non-finite = missing.

        Returns
        -------
        (n, 3) float64
            Points in this camera's frame, meters, one per valid pixel.

        Raises
        ------
        IntrinsicsError
            If the image shape differs from ``(height, width)``.
        DepthImageError
            If the image is not of a floating dtype.
        """
        z = self._check_depth_image(depth)
        rows, cols = np.nonzero(np.isfinite(z) & (z > 0.0))
        return self.deproject(np.stack([cols, rows], axis=-1), z[rows, cols])

    def project_to_image(self, points: ArrayLike) -> NDArray[np.float32]:
        """Render a point cloud into a depth image with a z-buffer.

        Parameters
        ----------
        points : (n, 3) float
            Points in this camera's frame, meters. Points behind the camera (z <= 0) or
            outside the image are dropped.

        Returns
        -------
        (height, width) float32
            Depth of the nearest point at each pixel, meters; 0 where no point lands.

        Raises
        ------
        GeometryError
            If ``points`` is not a finite (n, 3) array.
        """
        p = as_float_array(points, "points", (3,))
        if p.ndim != 2:
            raise GeometryError(f"points must have shape (n, 3), got shape {p.shape}")
        pixels, in_image = self.project_to_pixels(p)
        flat = pixels[in_image, 1] * self.width + pixels[in_image, 0]
        buffer = np.full(self.width * self.height, np.inf)
        np.minimum.at(buffer, flat, p[in_image, 2])
        buffer[np.isinf(buffer)] = 0.0
        return buffer.reshape(self.shape).astype(np.float32)
