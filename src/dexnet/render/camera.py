"""Virtual and calibrated cameras: intrinsics plus the pose of the world in the camera.

A :class:`Camera` holds :class:`~dexnet.geometry.CameraIntrinsics` and ``T_camera_world``
(maps world points into the OpenCV camera frame: x right, y down, z forward; depth is
camera-frame z). Cameras come from :func:`sample_cameras` (thesis distributions, see
:class:`~dexnet.render.config.CameraSamplingConfig`) or from calibration files
(:func:`load_camera`: a gqcnn ``.intr`` file plus a ``.tf`` pose file).
"""

from __future__ import annotations

from dataclasses import dataclass
from os import PathLike
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import CameraError
from dexnet.geometry import (
    CameraIntrinsics,
    invert_transform,
    is_rigid_transform,
    sample_camera_poses,
    transform_points,
)
from dexnet.render.config import CameraSamplingConfig
from dexnet.render.tf_files import read_tf

__all__ = ["Camera", "load_camera", "sample_cameras"]


@dataclass(frozen=True, eq=False)
class Camera:
    """A pinhole camera placed in the world.

    Parameters
    ----------
    intrinsics : CameraIntrinsics
        Focal lengths, principal point and image size, pixels.
    T_camera_world : (4, 4) float
        Rigid transform mapping world points into the camera frame, meters.

    Raises
    ------
    CameraError
        If ``T_camera_world`` is not a finite proper rigid transform.
    """

    intrinsics: CameraIntrinsics
    T_camera_world: NDArray[np.float64]

    def __post_init__(self) -> None:
        if not isinstance(self.intrinsics, CameraIntrinsics):
            raise CameraError(
                f"intrinsics must be a CameraIntrinsics, got {type(self.intrinsics).__name__}"
            )
        T = np.asarray(self.T_camera_world, dtype=np.float64)
        if T.shape != (4, 4) or not bool(is_rigid_transform(T)):
            raise CameraError(
                f"T_camera_world must be a finite (4, 4) rigid transform, got shape {T.shape}"
                + (f":\n{T}" if T.shape == (4, 4) else "")
            )
        T = T.copy()
        T.setflags(write=False)
        object.__setattr__(self, "T_camera_world", T)

    @classmethod
    def from_pose(cls, intrinsics: CameraIntrinsics, T_world_camera: ArrayLike) -> Camera:
        """Camera from its pose ``T_world_camera`` (as returned by the geometry samplers).

        Parameters
        ----------
        intrinsics : CameraIntrinsics
            Focal lengths, principal point and image size, pixels.
        T_world_camera : (4, 4) float
            Rigid transform mapping camera-frame points (OpenCV: x right, y down, z forward)
            into the world frame, meters: the camera's pose in the world.

        Returns
        -------
        Camera
            With ``T_camera_world`` the closed-form inverse of ``T_world_camera``.

        Raises
        ------
        GeometryError
            If ``T_world_camera`` is not a finite (4, 4) array.
        CameraError
            If it is not a proper rigid transform.
        """
        return cls(intrinsics, invert_transform(np.asarray(T_world_camera, dtype=np.float64)))

    @property
    def T_world_camera(self) -> NDArray[np.float64]:
        """(4, 4) float64: the camera pose in the world."""
        return invert_transform(self.T_camera_world)

    @property
    def position(self) -> NDArray[np.float64]:
        """(3,) float64: camera center, meters, world frame."""
        return self.T_world_camera[:3, 3]

    @property
    def shape(self) -> tuple[int, int]:
        """``(height, width)`` of this camera's images."""
        return self.intrinsics.shape

    def to_camera(self, points_world: ArrayLike) -> NDArray[np.float64]:
        """Map (..., 3) world points (meters) into the camera frame."""
        return transform_points(self.T_camera_world, points_world)

    def project(self, points_world: ArrayLike) -> NDArray[np.float64]:
        """Float pixel coordinates ``(u, v)``, shape (..., 2), of (..., 3) world points.

        Raises
        ------
        ValueError
            If a point lies at or behind the camera plane (z <= 0).
        """
        return self.intrinsics.project(self.to_camera(points_world))

    def point_cloud(self, depth: ArrayLike) -> NDArray[np.float64]:
        """World-frame points (n, 3) of the valid pixels of a (height, width) depth image."""
        return transform_points(self.T_world_camera, self.intrinsics.point_cloud(depth))


def sample_cameras(
    rng: np.random.Generator, n: int, config: CameraSamplingConfig | None = None
) -> list[Camera]:
    """Draw ``n`` cameras from the thesis distribution.

    Poses come from :func:`dexnet.geometry.sample_camera_poses` (uniform in radius, polar
    angle, azimuth and roll around ``config.target``); each camera then draws one focal
    length (fx = fy) and principal-point offsets from the image center ``((w-1)/2, (h-1)/2)``.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness.
    n : int
        Number of cameras.
    config : CameraSamplingConfig, optional
        Ranges; default Dex-Net 2.0.

    Returns
    -------
    list of Camera
    """
    config = config or CameraSamplingConfig()
    poses = sample_camera_poses(
        rng, n, config.radius_range, config.polar_range, config.azimuth_range,
        config.roll_range, target=config.target,
    )  # fmt: skip
    focal = rng.uniform(*config.focal_range, size=n)
    du = rng.uniform(*config.cx_offset_range, size=n)
    dv = rng.uniform(*config.cy_offset_range, size=n)
    center_u, center_v = 0.5 * (config.width - 1), 0.5 * (config.height - 1)
    return [
        Camera.from_pose(
            CameraIntrinsics(
                fx=f,
                fy=f,
                cx=center_u + a,
                cy=center_v + b,
                width=config.width,
                height=config.height,
                frame="virtual_camera",
            ),
            pose,
        )
        for f, a, b, pose in zip(focal, du, dv, poses, strict=True)
    ]


def load_camera(
    intrinsics_path: str | PathLike[str], pose_path: str | PathLike[str] | None = None
) -> Camera:
    """A calibrated camera from a gqcnn ``.intr`` file and a pose file.

    Parameters
    ----------
    intrinsics_path : path
        gqcnn/perception ``.intr`` JSON.
    pose_path : path, optional
        ``.tf`` file (from-frame = the camera, to-frame = the world; see
        :func:`~dexnet.render.tf_files.read_tf`), or a ``.npy``/text file holding the
        (4, 4) ``T_world_camera``. None puts the camera at the world origin.

    Raises
    ------
    IntrinsicsError
        If the intrinsics file is invalid.
    CameraError
        If the pose file is invalid, or a ``.tf`` file's from-frame is not the intrinsics
        frame.
    """
    intrinsics = CameraIntrinsics.load(intrinsics_path)
    if pose_path is None:
        return Camera(intrinsics, np.eye(4))
    path = Path(pose_path)
    if path.suffix == ".tf":
        tf = read_tf(path)
        if tf.from_frame != intrinsics.frame:
            raise CameraError(
                f"{path} maps frame {tf.from_frame!r} to {tf.to_frame!r}, but the intrinsics "
                f"{intrinsics_path} are for frame {intrinsics.frame!r}; pass the matching pair"
            )
        return Camera.from_pose(intrinsics, tf.matrix)
    try:
        matrix = np.load(path) if path.suffix == ".npy" else np.loadtxt(path)
    except (OSError, ValueError) as error:
        raise CameraError(f"cannot read a 4x4 camera pose from {path}: {error}") from error
    matrix = np.asarray(matrix, dtype=np.float64)
    if matrix.shape != (4, 4):
        raise CameraError(f"{path}: expected a (4, 4) T_world_camera, got shape {matrix.shape}")
    return Camera.from_pose(intrinsics, matrix)
