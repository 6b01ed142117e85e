"""Reading observations from files or uploaded bytes: depth (.npy, 16-bit PNG), masks, poses.

Shared by ``dexnet plan`` and the HTTP service. Untrusted bytes are checked before they are
decoded: the format is recognised by its magic number (never by a file name), ``.npy``
headers are read first (no pickles, no object dtypes, at most :data:`MAX_PIXELS`), and PNG
headers give the size before any pixel is decompressed.
"""

from __future__ import annotations

import io
import json
import struct
from os import PathLike
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dexnet.errors import CameraError, DepthImageError, IntrinsicsError
from dexnet.geometry import CameraIntrinsics

__all__ = [
    "MAX_PIXELS",
    "decode_image",
    "intrinsics_from_values",
    "parse_pose",
    "read_image",
    "read_intrinsics",
]

#: Largest image accepted (pixels): 4096 × 4096, far above any depth sensor.
MAX_PIXELS = 4096 * 4096

_NPY_MAGIC = b"\x93NUMPY"
_PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _check_size(shape: tuple[int, ...], name: str) -> None:
    if len(shape) not in (2, 3) or (len(shape) == 3 and shape[2] not in (1, 3, 4)):
        raise DepthImageError(f"{name}: expected an (H, W) or (H, W, 1) image, got shape {shape}")
    if shape[0] * shape[1] > MAX_PIXELS or min(shape[:2]) < 1:
        raise DepthImageError(
            f"{name}: {shape[0]}x{shape[1]} pixels is outside 1..{MAX_PIXELS} pixels"
        )


def _decode_npy(data: bytes, name: str) -> NDArray:
    stream = io.BytesIO(data)
    try:
        version = np.lib.format.read_magic(stream)
        if version == (1, 0):
            shape, _, dtype = np.lib.format.read_array_header_1_0(stream)
        else:
            shape, _, dtype = np.lib.format.read_array_header_2_0(stream)
    except (ValueError, OSError) as error:
        raise DepthImageError(f"{name}: not a valid .npy file ({error})") from None
    if dtype.hasobject or dtype.kind not in "uif" or dtype.itemsize > 8:
        raise DepthImageError(f"{name}: .npy dtype {dtype} is not a numeric image type")
    _check_size(tuple(shape), name)
    try:
        return np.load(io.BytesIO(data), allow_pickle=False)
    except (ValueError, OSError, EOFError) as error:
        raise DepthImageError(f"{name}: truncated or corrupt .npy data ({error})") from None


def _decode_png(data: bytes, name: str) -> NDArray:
    if len(data) < 33 or data[12:16] != b"IHDR":
        raise DepthImageError(f"{name}: PNG without a valid header")
    width, height = struct.unpack(">II", data[16:24])
    _check_size((height, width), name)
    import cv2

    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise DepthImageError(f"{name}: corrupt PNG data")
    if image.ndim == 3:
        image = image[..., ::-1] if image.shape[2] == 3 else image[..., [2, 1, 0, 3]]
    return image


def decode_image(data: bytes, name: str = "image") -> NDArray:
    """Array of an ``.npy`` or PNG file's bytes (format from the magic number).

    Parameters
    ----------
    data : bytes
        Whole file contents: an ``.npy`` file (numeric dtype, no pickles) or a PNG.
    name : str
        The file or form field the bytes came from, used in error messages.

    Returns
    -------
    (H, W) or (H, W, C) array
        The stored dtype, unconverted (PNG: uint8 or uint16; a 16-bit depth PNG is usually
        millimeters), image pixel rows ``v`` by columns ``u``; C is 1, 3 or 4 (color PNGs
        in RGB(A) order). At most :data:`MAX_PIXELS` pixels.

    Raises
    ------
    DepthImageError
        Empty, unknown format, corrupt, pickled/object data, or too many pixels.
    """
    if not data:
        raise DepthImageError(f"{name}: empty file")
    if data.startswith(_NPY_MAGIC):
        return _decode_npy(data, name)
    if data.startswith(_PNG_MAGIC):
        return _decode_png(data, name)
    raise DepthImageError(f"{name}: not a .npy or PNG file (unrecognised first bytes)")


def read_image(path: str | PathLike[str]) -> NDArray:
    """:func:`decode_image` of a file on disk.

    Raises
    ------
    DepthImageError
        If the file cannot be read or decoded.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise DepthImageError(f"cannot read {path}: {error.strerror or error}") from None
    return decode_image(data, str(path))


def read_intrinsics(data: bytes | str, name: str = "intrinsics") -> CameraIntrinsics:
    """Intrinsics from ``.intr`` JSON text or bytes.

    Parameters
    ----------
    data : bytes or str
        gqcnn ``.intr`` JSON (``_fx _fy _cx _cy _width _height``, optional ``_skew``,
        ``_frame``; pixels); bytes must be UTF-8.
    name : str
        The file or form field the data came from, used in error messages.

    Returns
    -------
    CameraIntrinsics

    Raises
    ------
    IntrinsicsError
        Not UTF-8 / JSON, or missing or invalid keys.
    """
    if isinstance(data, bytes):
        try:
            data = data.decode("utf-8")
        except UnicodeDecodeError:
            raise IntrinsicsError(f"{name}: not UTF-8 JSON text") from None
    return CameraIntrinsics.from_json(data, source=name)


def intrinsics_from_values(
    fx: float, fy: float, cx: float, cy: float, width: int, height: int
) -> CameraIntrinsics:
    """Intrinsics from numbers (pixels); the image size comes from the depth image.

    Parameters
    ----------
    fx, fy : float
        Focal lengths, pixels, > 0.
    cx, cy : float
        Principal point ``(u, v)`` = (column, row), pixels.
    width, height : int
        Image size, pixels (the depth image's ``(H, W)`` reversed).

    Returns
    -------
    CameraIntrinsics
        Zero skew, frame ``"camera"``.

    Raises
    ------
    IntrinsicsError
        If a focal length is not positive, a value is not finite, or a size is not a
        positive integer.
    """
    return CameraIntrinsics(fx=fx, fy=fy, cx=cx, cy=cy, width=width, height=height)


def parse_pose(text: str, name: str = "camera pose") -> NDArray[np.float64]:
    """(4, 4) float64 ``T_world_camera`` from JSON text (nested lists or 16 numbers).

    Parameters
    ----------
    text : str
        JSON of the camera pose in the world, meters: a 4 × 4 nested list, or 16 numbers
        in row-major order. Rigidity is not checked here.
    name : str
        The file or form field the text came from, used in error messages.

    Returns
    -------
    (4, 4) float64
        ``T_world_camera``: maps camera-frame points into the world frame.

    Raises
    ------
    CameraError
        Not JSON, not 16 finite numbers.
    """
    try:
        values = np.asarray(json.loads(text), dtype=np.float64)
    except (json.JSONDecodeError, TypeError, ValueError):
        raise CameraError(f"{name}: expected JSON with a 4x4 matrix of numbers") from None
    if values.size != 16 or not np.all(np.isfinite(values)):
        raise CameraError(f"{name}: expected 16 finite numbers, got shape {values.shape}")
    return values.reshape(4, 4)
