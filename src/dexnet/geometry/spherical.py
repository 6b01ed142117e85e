"""Camera poses on spherical coordinates around a target, in the OpenCV camera convention.

World frame: z up (table plane z = 0). Spherical coordinates ``(radius, polar, azimuth)``:
``polar`` is the angle from world +z (0 = straight above the target), ``azimuth`` the angle
from world +x about +z. Camera frame: x right, y down in the image, z along the optical
axis, which passes through the target. Every pose is returned as ``T_world_camera``
(camera coordinates to world coordinates).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import ConfigError, GeometryError
from dexnet.geometry._validation import as_float_array, as_range
from dexnet.geometry.rotations import rotation_about_z
from dexnet.geometry.tolerances import PARALLEL_TOL
from dexnet.geometry.transforms import make_transform

__all__ = [
    "camera_pose_from_spherical",
    "camera_pose_looking_at",
    "sample_camera_poses",
    "spherical_to_cartesian",
]

#: Up vectors tried, in order, when the viewing direction is parallel to ``up``. For a camera
#: straight above the target with up = +z, world -x as "up" makes image down (camera +y)
#: world +x — the limit of :func:`camera_pose_from_spherical` as polar → 0 at azimuth 0.
_FALLBACK_UPS = np.array([[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def _unit(vectors: NDArray[np.float64]) -> NDArray[np.float64]:
    return vectors / np.linalg.norm(vectors, axis=-1, keepdims=True)


def camera_pose_looking_at(
    eye: ArrayLike, target: ArrayLike, up: ArrayLike = (0.0, 0.0, 1.0)
) -> NDArray[np.float64]:
    """Pose of a camera at ``eye`` whose optical axis passes through ``target``.

    The camera z axis points from ``eye`` to ``target``; camera x (image right) is
    ``z × up`` normalized and camera y (image down) is ``z × x``, so world ``up`` appears
    towards the top of the image. If the viewing direction is parallel to ``up`` (within
    :data:`~dexnet.geometry.tolerances.PARALLEL_TOL`), ``up`` is replaced by world -x (or
    world -y if the view is also parallel to x): a camera straight above the target then
    has image down along world +x.

    Parameters
    ----------
    eye : (..., 3) float
        Camera centers, meters, world frame.
    target : (..., 3) float
        Points the optical axes pass through, meters, world frame; must differ from ``eye``.
    up : (..., 3) float
        World direction that should point up in the image; need not be unit length.

    Returns
    -------
    (..., 4, 4) float64
        ``T_world_camera``: columns of the rotation are the camera x, y, z axes in world
        coordinates and the translation is ``eye``.

    Raises
    ------
    GeometryError
        If ``eye`` equals ``target``, ``up`` is zero, or shapes are wrong.
    """
    e = as_float_array(eye, "eye", (3,))
    t = as_float_array(target, "target", (3,))
    u = as_float_array(up, "up", (3,))
    view = t - e
    if np.any(np.linalg.norm(view, axis=-1) == 0.0):
        raise GeometryError(f"eye and target coincide (shapes {e.shape}, {t.shape}); no view axis")
    if np.any(np.linalg.norm(u, axis=-1) == 0.0):
        raise GeometryError(f"up (shape {u.shape}) has zero-length entries")
    z_axis = _unit(view)
    z_axis, u = np.broadcast_arrays(z_axis, _unit(u))
    x_axis = np.cross(z_axis, u)
    for fallback in _FALLBACK_UPS:
        parallel = np.linalg.norm(x_axis, axis=-1, keepdims=True) < PARALLEL_TOL
        x_axis = np.where(parallel, np.cross(z_axis, fallback), x_axis)
    x_axis = _unit(x_axis)
    y_axis = np.cross(z_axis, x_axis)
    rotation = np.stack([x_axis, y_axis, z_axis], axis=-1)
    return make_transform(rotation, np.broadcast_to(e, z_axis.shape))


def spherical_to_cartesian(
    radius: ArrayLike, polar: ArrayLike, azimuth: ArrayLike
) -> NDArray[np.float64]:
    """Cartesian coordinates of spherical coordinates (broadcasting).

    Parameters
    ----------
    radius : (...) float
        Distance from the origin, meters.
    polar : (...) float
        Angle from +z, radians.
    azimuth : (...) float
        Angle from +x about +z, radians.

    Returns
    -------
    (..., 3) float64
        ``radius · (sin polar cos azimuth, sin polar sin azimuth, cos polar)``, meters.
    """
    r = as_float_array(radius, "radius")
    p = as_float_array(polar, "polar")
    a = as_float_array(azimuth, "azimuth")
    r, p, a = np.broadcast_arrays(r, p, a)
    return r[..., None] * np.stack(
        [np.sin(p) * np.cos(a), np.sin(p) * np.sin(a), np.cos(p)], axis=-1
    )


def camera_pose_from_spherical(
    radius: ArrayLike,
    polar: ArrayLike,
    azimuth: ArrayLike,
    target: ArrayLike = (0.0, 0.0, 0.0),
    roll: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    """Pose of a camera on a sphere around ``target``, looking at it (broadcasting).

    The camera sits at ``target + spherical_to_cartesian(radius, polar, azimuth)``. With
    ``roll = 0`` image right (camera x) is the azimuthal direction
    ``(-sin azimuth, cos azimuth, 0)``, which equals :func:`camera_pose_looking_at` with
    up = +z for ``0 < polar < π`` and stays well defined at polar = 0 (straight above;
    image down is then ``(cos azimuth, sin azimuth, 0)``). ``roll`` then rotates the camera
    about its own optical axis: ``T_world_camera @ Rz(roll)``, so positive roll turns camera
    x towards camera y.

    Parameters
    ----------
    radius : (...) float
        Distance from the target, meters; must be > 0.
    polar : (...) float
        Angle of the camera position from world +z, radians.
    azimuth : (...) float
        Angle of the camera position from world +x about +z, radians.
    target : (..., 3) float
        Point the optical axis passes through, meters, world frame.
    roll : (...) float
        Rotation about the optical axis, radians.

    Returns
    -------
    (..., 4, 4) float64
        ``T_world_camera``.

    Raises
    ------
    GeometryError
        If a radius is not positive, or an input is malformed or non-finite.
    """
    r = as_float_array(radius, "radius")
    if np.any(r <= 0.0):
        raise GeometryError(f"radius (shape {r.shape}) must be > 0 meters, got min {np.min(r)}")
    p = as_float_array(polar, "polar")
    a = as_float_array(azimuth, "azimuth")
    t = as_float_array(target, "target", (3,))
    roll_angle = as_float_array(roll, "roll")
    r, p, a, roll_angle = np.broadcast_arrays(r, p, a, roll_angle)

    direction = spherical_to_cartesian(1.0, p, a)  # target → camera, unit
    z_axis = -direction
    x_axis = np.stack([-np.sin(a), np.cos(a), np.zeros_like(a)], axis=-1)
    y_axis = np.cross(z_axis, x_axis)
    rotation = np.stack([x_axis, y_axis, z_axis], axis=-1) @ rotation_about_z(roll_angle)
    return make_transform(rotation, t + r[..., None] * direction)


def sample_camera_poses(
    rng: np.random.Generator,
    n: int,
    radius_range: Sequence[float],
    polar_range: Sequence[float],
    azimuth_range: Sequence[float] = (0.0, 2.0 * np.pi),
    roll_range: Sequence[float] = (0.0, 0.0),
    target: ArrayLike = (0.0, 0.0, 0.0),
) -> NDArray[np.float64]:
    """Draw camera poses uniformly in each spherical coordinate (Dex-Net 2.0 rendering).

    Radius, polar angle, azimuth and roll are independent and uniform on their ranges
    (uniform in the polar *angle*, not in solid angle, as in the original dex-net). The
    Dex-Net 2.0 values (thesis 4.1) are ``radius_range=(0.65, 0.75)``,
    ``polar_range=(0.05 * π, 0.1 * π)``.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness.
    n : int
        Number of poses.
    radius_range : (low, high) float
        Meters; low must be > 0.
    polar_range, azimuth_range, roll_range : (low, high) float
        Radians; ``low == high`` fixes the coordinate.
    target : (3,) float
        Point every optical axis passes through, meters, world frame.

    Returns
    -------
    (n, 4, 4) float64
        ``T_world_camera`` for each sample.

    Raises
    ------
    ConfigError
        If ``n`` is not a non-negative integer, a range has low > high, or the radius range
        is not within (0, inf).
    GeometryError
        If ``target`` is not a finite (3,) point.
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
        raise ConfigError(f"n must be a non-negative integer, got {n!r}")
    ranges = [
        as_range(value, name)
        for value, name in [
            (radius_range, "radius_range"),
            (polar_range, "polar_range"),
            (azimuth_range, "azimuth_range"),
            (roll_range, "roll_range"),
        ]
    ]
    if ranges[0][0] <= 0.0:
        raise ConfigError(f"radius_range must be within (0, inf) meters, got {ranges[0]}")
    radius, polar, azimuth, roll = (rng.uniform(low, high, size=n) for low, high in ranges)
    t = as_float_array(target, "target", (3,))
    if t.shape != (3,):
        raise GeometryError(f"target must have shape (3,), got shape {t.shape}")
    return camera_pose_from_spherical(radius, polar, azimuth, target=t, roll=roll)
