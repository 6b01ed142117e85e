"""Grasps in images: 3D grasps projected to image grasps and image grasps lifted back to 3D.

Conventions (DESIGN.md section 3; pixels ``(u, v)`` = (column, row), OpenCV camera frame):

- Parallel jaw, :class:`ImageGraspBatch`: center pixel, ``angle`` of the grasp axis in the
  image from +u towards +v (radians; the tangent of the projected axis line at the center,
  so it is exact under perspective), ``depth`` = camera-frame z of the 3D center (meters),
  ``width`` = distance between the projected open jaw tips (pixels).
- Suction, :class:`ImageSuctionGraspBatch`: center pixel, ``depth`` of the contact point,
  ``approach_angle`` between the approach and the optical axis (+z), and ``angle``, the
  direction ``atan2(a_y, a_x)`` of the approach's component across the optical axis in
  image axes (0 when the approach is along +z); thumbnails put it along the middle column.

Lifting back (as gqcnn's ``Grasp2D.pose()``): the 3D center is the deprojected center
pixel; the axis is the direction perpendicular to the optical axis whose projection has
the image angle; the approach is the optical axis. So image → 3D → image is exact, and
3D → image → 3D is exact for axes perpendicular to the optical axis (a top-down camera and
a grasp parallel to the table) and otherwise keeps the axis' image line.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from os import PathLike

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import GeometryError
from dexnet.geometry import CameraIntrinsics, transform_points, transform_vectors
from dexnet.grasps import ParallelJawGrasp, SuctionGrasp
from dexnet.render.tolerances import TABLE_PARALLEL_MAX_ANGLE

__all__ = [
    "ImageGraspBatch",
    "ImageSuctionGraspBatch",
    "axis_parallel_to_table",
    "in_image",
    "project_grasps",
    "project_suction_grasps",
    "unoccluded",
]


def _array(value: ArrayLike, shape: tuple[int, ...], name: str) -> NDArray[np.float64]:
    array = np.asarray(value, dtype=np.float64)
    if array.shape[1:] != shape[1:] or not np.all(np.isfinite(array)):
        raise GeometryError(f"{name} must be a finite array of shape {shape}, got {array.shape}")
    return array


@dataclass(frozen=True)
class ImageGraspBatch:
    """N parallel-jaw image grasps (see the module docstring).

    Attributes
    ----------
    centers : (N, 2) float64
        Pixels ``(u, v)``.
    angles : (N,) float64
        Radians, axis direction ``(cos, sin)`` in ``(u, v)``.
    depths : (N,) float64
        Meters, camera-frame z of the grasp center.
    widths : (N,) float64
        Pixels between the open jaw tips.
    """

    centers: NDArray[np.float64]
    angles: NDArray[np.float64]
    depths: NDArray[np.float64]
    widths: NDArray[np.float64]

    def __post_init__(self) -> None:
        n = len(np.atleast_2d(self.centers))
        object.__setattr__(self, "centers", _array(np.reshape(self.centers, (-1, 2)), (n, 2),
                                                   "centers"))  # fmt: skip
        for name in ("angles", "depths", "widths"):
            object.__setattr__(self, name, _array(np.reshape(getattr(self, name), -1), (n,), name))

    def __len__(self) -> int:
        return len(self.centers)

    def __getitem__(self, index) -> ImageGraspBatch:
        index = np.atleast_1d(np.arange(len(self))[index])
        return ImageGraspBatch(self.centers[index], self.angles[index], self.depths[index],
                               self.widths[index])  # fmt: skip

    @property
    def axes(self) -> NDArray[np.float64]:
        """(N, 2) unit axis directions in ``(u, v)``."""
        return np.stack([np.cos(self.angles), np.sin(self.angles)], axis=-1)

    @property
    def endpoints(self) -> NDArray[np.float64]:
        """(N, 2, 2) pixel coordinates of the two jaw tips, ``center ∓ width/2 · axis``."""
        half = 0.5 * self.widths[:, None] * self.axes
        return np.stack([self.centers - half, self.centers + half], axis=1)

    def poses(self, intrinsics: CameraIntrinsics) -> tuple[NDArray, NDArray]:
        """3D grasp frames ``T_camera_grasp`` (N, 4, 4) and opening widths (N,) in meters."""
        centers = intrinsics.deproject(self.centers, self.depths)
        b_y = np.sin(self.angles) / intrinsics.fy
        b_x = (np.cos(self.angles) - intrinsics.skew * b_y) / intrinsics.fx
        axes = np.stack([b_x, b_y, np.zeros_like(b_x)], axis=-1)
        axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
        pixel_length = np.hypot(intrinsics.fx * axes[:, 0] + intrinsics.skew * axes[:, 1],
                                intrinsics.fy * axes[:, 1])  # fmt: skip
        T = np.zeros((len(self), 4, 4))
        T[:, :3, 0] = axes
        T[:, :3, 2] = (0.0, 0.0, 1.0)
        T[:, :3, 1] = np.cross(T[:, :3, 2], axes)
        T[:, :3, 3] = centers
        T[:, 3, 3] = 1.0
        return T, self.widths * self.depths / pixel_length

    def to_grasps(
        self, intrinsics: CameraIntrinsics, T_frame_camera: ArrayLike | None = None
    ) -> list[ParallelJawGrasp]:
        """3D grasps in the frame of ``T_frame_camera`` (default: the camera frame).

        Each grasp is lifted as in :meth:`poses`: center = deprojected center pixel, axis
        perpendicular to the optical axis, approach along the optical axis (+z).

        Parameters
        ----------
        intrinsics : CameraIntrinsics
            Of the camera the image grasps are in, pixels.
        T_frame_camera : (4, 4) float, optional
            Rigid transform mapping camera-frame points into the wanted frame (e.g.
            ``T_world_camera`` or ``T_obj_camera``), meters; None keeps the camera frame.

        Returns
        -------
        list of ParallelJawGrasp
            N grasps: centers in meters, unit axes, opening widths in meters, all in the
            frame of ``T_frame_camera``; the approach angle is the one whose approach is
            closest to the camera's optical axis.
        """
        T, widths = self.poses(intrinsics)
        if T_frame_camera is not None:
            T = np.asarray(T_frame_camera, dtype=np.float64) @ T
        return [ParallelJawGrasp.from_frame(t, w) for t, w in zip(T, widths, strict=True)]

    def save(self, path: str | PathLike[str]) -> None:
        """Write an ``.npz`` with arrays ``centers, angles, depths, widths``."""
        np.savez(path, centers=self.centers, angles=self.angles, depths=self.depths,
                 widths=self.widths)  # fmt: skip

    @classmethod
    def load(cls, path: str | PathLike[str]) -> ImageGraspBatch:
        """Read an ``.npz`` written by :meth:`save`."""
        with np.load(path) as data:
            return cls(data["centers"], data["angles"], data["depths"], data["widths"])


def _project(points: NDArray, intrinsics: CameraIntrinsics) -> NDArray[np.float64]:
    if np.any(points[..., 2] <= 0):
        behind = int(np.count_nonzero(points[..., 2] <= 0))
        raise GeometryError(
            f"{behind} of {points[..., 2].size} grasp points lie at or behind the camera plane "
            "(camera-frame z <= 0)"
        )
    return intrinsics.project(points)


def project_grasps(
    grasps: Sequence[ParallelJawGrasp] | None,
    T_camera_obj: ArrayLike,
    intrinsics: CameraIntrinsics,
    *,
    centers: ArrayLike | None = None,
    axes: ArrayLike | None = None,
    widths: ArrayLike | None = None,
) -> ImageGraspBatch:
    """Project parallel-jaw grasps (object frame) into an image.

    Parameters
    ----------
    grasps : sequence of ParallelJawGrasp, or None to pass arrays instead
    T_camera_obj : (4, 4) float
        Maps object-frame points into the camera frame.
    intrinsics : CameraIntrinsics
        Of that camera, pixels.
    centers, axes : (N, 3) float, optional
        Jaw centers (meters) and unit axes, object frame, when ``grasps`` is None.
    widths : (N,) float, optional
        Opening widths, meters.

    Returns
    -------
    ImageGraspBatch
        Center pixels ``(u, v)``, image angles of the axes (radians from +u towards +v),
        camera-frame depths of the centers (meters) and widths between the projected jaw
        tips (pixels).

    Raises
    ------
    GeometryError
        If ``centers`` or ``axes`` are not finite (N, 3) arrays, or a jaw center or tip lies
        at or behind the camera plane.
    """
    if grasps is not None:
        centers = np.array([g.center for g in grasps]).reshape(-1, 3)
        axes = np.array([g.axis for g in grasps]).reshape(-1, 3)
        widths = np.array([g.width for g in grasps])
    c = transform_points(T_camera_obj, _array(centers, (0, 3), "centers"))
    a = transform_vectors(T_camera_obj, _array(axes, (0, 3), "axes"))
    w = np.asarray(widths, dtype=np.float64).reshape(-1)
    uv = _project(c, intrinsics)
    z = c[:, 2:3]
    tangent = a * z - c * a[:, 2:3]  # d/dt of (x, y) / z along the axis, times z²
    du = intrinsics.fx * tangent[:, 0] + intrinsics.skew * tangent[:, 1]
    dv = intrinsics.fy * tangent[:, 1]
    tips = _project(np.stack([c - 0.5 * w[:, None] * a, c + 0.5 * w[:, None] * a], 1), intrinsics)
    width_px = np.linalg.norm(tips[:, 1] - tips[:, 0], axis=-1)
    return ImageGraspBatch(uv, np.arctan2(dv, du), c[:, 2], width_px)


@dataclass(frozen=True)
class ImageSuctionGraspBatch:
    """N suction image grasps (see the module docstring).

    Attributes
    ----------
    centers : (N, 2) float64
        Pixels ``(u, v)`` of the contact point.
    angles : (N,) float64
        In-plane direction of the approach, radians from +u towards +v.
    approach_angles : (N,) float64
        Angle between the approach and the optical axis, radians in [0, π].
    depths : (N,) float64
        Camera-frame z of the contact point, meters.
    """

    centers: NDArray[np.float64]
    angles: NDArray[np.float64]
    approach_angles: NDArray[np.float64]
    depths: NDArray[np.float64]

    def __post_init__(self) -> None:
        n = len(np.atleast_2d(self.centers))
        object.__setattr__(self, "centers", _array(np.reshape(self.centers, (-1, 2)), (n, 2),
                                                   "centers"))  # fmt: skip
        for name in ("angles", "approach_angles", "depths"):
            object.__setattr__(self, name, _array(np.reshape(getattr(self, name), -1), (n,), name))

    def __len__(self) -> int:
        return len(self.centers)

    def poses(self, intrinsics: CameraIntrinsics) -> tuple[NDArray, NDArray]:
        """Contact points (N, 3) and unit approaches (N, 3), camera frame."""
        points = intrinsics.deproject(self.centers, self.depths)
        s = np.sin(self.approach_angles)
        approaches = np.stack([s * np.cos(self.angles), s * np.sin(self.angles),
                               np.cos(self.approach_angles)], axis=-1)  # fmt: skip
        return points, approaches

    def to_grasps(
        self, intrinsics: CameraIntrinsics, T_frame_camera: ArrayLike | None = None
    ) -> list[SuctionGrasp]:
        """3D suction grasps in the frame of ``T_frame_camera`` (default: camera frame).

        Parameters
        ----------
        intrinsics : CameraIntrinsics
            Of the camera the image grasps are in, pixels.
        T_frame_camera : (4, 4) float, optional
            Rigid transform mapping camera-frame points into the wanted frame (e.g.
            ``T_world_camera`` or ``T_obj_camera``), meters; None keeps the camera frame.

        Returns
        -------
        list of SuctionGrasp
            N grasps: contact points (meters) and unit approaches (:meth:`poses`), in the
            frame of ``T_frame_camera``.
        """
        points, approaches = self.poses(intrinsics)
        if T_frame_camera is not None:
            points = transform_points(T_frame_camera, points)
            approaches = transform_vectors(T_frame_camera, approaches)
        return [SuctionGrasp(p, a) for p, a in zip(points, approaches, strict=True)]


def project_suction_grasps(
    points: ArrayLike, approaches: ArrayLike, T_camera_obj: ArrayLike, intrinsics: CameraIntrinsics
) -> ImageSuctionGraspBatch:
    """Project suction grasps: (N, 3) contact points (m) and approaches, object frame.

    Parameters
    ----------
    points : (N, 3) float
        Contact points, meters, object frame.
    approaches : (N, 3) float
        Approach directions (normalized here), object frame.
    T_camera_obj : (4, 4) float
        Maps object-frame points into the camera frame.
    intrinsics : CameraIntrinsics
        Of that camera, pixels.

    Returns
    -------
    ImageSuctionGraspBatch
        Center pixels ``(u, v)``, in-plane approach angles and approach angles to the
        optical axis (radians), and camera-frame depths of the contact points (meters).

    Raises
    ------
    GeometryError
        If ``points`` or ``approaches`` are not finite (N, 3) arrays, or a contact point lies
        at or behind the camera plane.
    """
    p = transform_points(T_camera_obj, _array(points, (0, 3), "points"))
    a = transform_vectors(T_camera_obj, _array(approaches, (0, 3), "approaches"))
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    return ImageSuctionGraspBatch(
        _project(p, intrinsics), np.arctan2(a[:, 1], a[:, 0]),
        np.arccos(np.clip(a[:, 2], -1.0, 1.0)), p[:, 2],
    )  # fmt: skip


def in_image(centers: ArrayLike, shape: tuple[int, int], margin: float = 0.0) -> NDArray:
    """(N,) bool: center pixels at least ``margin`` pixels inside a (height, width) image.

    A pixel's area is ``[u - 0.5, u + 0.5) × [v - 0.5, v + 0.5)``, so ``margin = 0`` keeps
    every center that rounds to a pixel of the image.

    Parameters
    ----------
    centers : (N, 2) float
        Image pixel coordinates ``(u, v)`` = (column, row).
    shape : (int, int)
        ``(height, width)`` of the image, pixels.
    margin : float
        Required distance from the image border, pixels.

    Returns
    -------
    (N,) bool
    """
    c = np.asarray(centers, dtype=np.float64).reshape(-1, 2)
    height, width = shape
    return (
        (c[:, 0] >= margin - 0.5) & (c[:, 0] < width - 0.5 - margin)
        & (c[:, 1] >= margin - 0.5) & (c[:, 1] < height - 0.5 - margin)
    )  # fmt: skip


def unoccluded(
    centers: ArrayLike, depths: ArrayLike, depth_image: ArrayLike, tolerance: float
) -> NDArray[np.bool_]:
    """(N,) bool: the image shows no surface nearer than ``depth - tolerance`` at the center.

    ``tolerance`` (meters) bounds how far behind the visible surface the grasp point may
    lie: a few millimeters for suction contacts (on the surface), about the object's
    half-thickness for parallel-jaw centers (inside the object). Centers outside the image
    or on missing pixels are False.

    Parameters
    ----------
    centers : (N, 2) float
        Image pixel coordinates ``(u, v)``; each is read at its nearest pixel.
    depths : (N,) float
        Camera-frame z of the grasp points, meters.
    depth_image : (H, W) float
        Rendered or sensor depth, camera-frame z in meters; 0 or non-finite = missing.
    tolerance : float
        Meters, see above.

    Returns
    -------
    (N,) bool
    """
    image = np.asarray(depth_image)
    c = np.asarray(centers, dtype=np.float64).reshape(-1, 2)
    inside = in_image(c, image.shape)
    col = np.where(inside, np.floor(c[:, 0] + 0.5), 0).astype(np.intp)
    row = np.where(inside, np.floor(c[:, 1] + 0.5), 0).astype(np.intp)
    seen = image[row, col]
    ok = np.isfinite(seen) & (seen > 0) & (seen >= np.asarray(depths).reshape(-1) - tolerance)
    return inside & ok


def axis_parallel_to_table(
    axes: ArrayLike, T_world_obj: ArrayLike | None = None,
    max_angle: float = TABLE_PARALLEL_MAX_ANGLE,
) -> NDArray[np.bool_]:  # fmt: skip
    """(N,) bool: grasp axes within ``max_angle`` (radians) of the table plane z = 0.

    Parameters
    ----------
    axes : (N, 3) float
        Unit grasp axes, object frame (or world frame if ``T_world_obj`` is None).
    T_world_obj : (4, 4) float, optional
        Object pose on the table.
    """
    a = np.asarray(axes, dtype=np.float64).reshape(-1, 3)
    if T_world_obj is not None:
        a = transform_vectors(T_world_obj, a)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    return np.abs(a[:, 2]) <= np.sin(max_angle)
