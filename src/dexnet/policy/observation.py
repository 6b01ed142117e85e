"""What a policy sees: a depth image with intrinsics, an optional mask and camera pose.

:meth:`Observation.create` is the boundary where sensor data enters planning: it converts
uint16 millimeters (or another integer scale) to float32 meters, checks shapes against the
intrinsics, refuses images with nothing to plan on, and inpaints missing pixels
(:func:`dexnet.render.inpaint_depth`). Everything inside the policies then works on float32
meters without holes, in the OpenCV camera frame of DESIGN.md section 3.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import CameraError, DepthImageError, IntrinsicsError
from dexnet.geometry import CameraIntrinsics, is_rigid_transform
from dexnet.render.preprocess import as_segmask, inpaint_depth

__all__ = ["Observation"]

#: Without a mask, the object is what lies this much nearer than the background (m).
_BACKGROUND_MARGIN = 0.01
#: ...where the background depth is this percentile of the valid depths (the table).
_BACKGROUND_PERCENTILE = 90.0
#: Support-plane fit without a camera pose: background points used, RANSAC trials, inlier
#: distance (m; several times the sensor noise) and the fewest inliers accepted.
_PLANE_POINTS = 4000
_PLANE_TRIALS = 200
_PLANE_INLIER = 0.003
_PLANE_MIN_INLIERS = 500


def _to_meters(image: ArrayLike, depth_scale: float | None) -> NDArray[np.float32]:
    array = np.asarray(image)
    if array.ndim == 3 and array.shape[2] == 1:
        array = array[..., 0]
    if array.ndim != 2:
        raise DepthImageError(f"depth image must have shape (H, W) or (H, W, 1), got {array.shape}")
    if array.dtype == np.bool_ or not (
        np.issubdtype(array.dtype, np.integer) or np.issubdtype(array.dtype, np.floating)
    ):
        raise DepthImageError(
            f"depth image dtype {array.dtype} is not supported; pass float meters or uint16 "
            "millimeters"
        )
    if np.issubdtype(array.dtype, np.integer):
        if array.dtype != np.uint16 and depth_scale is None:
            raise DepthImageError(
                f"integer depth image of dtype {array.dtype}: pass depth_scale (meters per "
                "unit); only uint16 defaults to millimeters"
            )
        scale = 0.001 if depth_scale is None else float(depth_scale)
        depth = array.astype(np.float64) * scale
    else:
        depth = array.astype(np.float64) * (1.0 if depth_scale is None else float(depth_scale))
    with np.errstate(invalid="ignore"):
        depth[~(np.isfinite(depth) & (depth > 0))] = 0.0
    if depth.max(initial=0.0) > 100.0:
        raise DepthImageError(
            f"depths up to {depth.max():.1f} m look like millimeters stored as float; pass "
            "meters or set depth_scale=0.001"
        )
    return depth.astype(np.float32)


@dataclass(frozen=True, eq=False)
class Observation:
    """A prepared depth observation; build it with :meth:`create`.

    Attributes
    ----------
    depth : (H, W) float32
        Camera-frame z, meters, no missing pixels (inpainted).
    intrinsics : CameraIntrinsics
        Of the camera that took the image; its shape is ``(H, W)``.
    segmask : (H, W) bool or None
        Pixels of the object(s) to grasp; grasps are restricted to it.
    T_world_camera : (4, 4) float64 or None
        Camera pose in the table frame (z up, table z = 0); enables table-relative limits.
    missing : (H, W) bool
        Pixels that were missing in the sensor image.
    preprocess_seconds : float
        Time spent converting and inpainting.
    """

    depth: NDArray[np.float32]
    intrinsics: CameraIntrinsics
    segmask: NDArray[np.bool_] | None = None
    T_world_camera: NDArray[np.float64] | None = None
    missing: NDArray[np.bool_] | None = None
    preprocess_seconds: float = 0.0

    @classmethod
    def create(
        cls,
        depth: ArrayLike,
        intrinsics: CameraIntrinsics,
        segmask: ArrayLike | None = None,
        T_world_camera: ArrayLike | None = None,
        *,
        depth_scale: float | None = None,
        inpaint: bool = True,
    ) -> Observation:
        """Validate and prepare sensor data.

        Parameters
        ----------
        depth : (H, W) or (H, W, 1) array
            float meters (0/NaN = missing), uint16 millimeters, or any integer type with
            ``depth_scale``.
        intrinsics : CameraIntrinsics
            Must have ``(height, width) == (H, W)``.
        segmask : (H, W) array, optional
            bool, 0/1 or 0/255; nonzero = object.
        T_world_camera : (4, 4) float, optional
            Camera pose in the table frame.
        depth_scale : float, optional
            Meters per unit of the stored values (default 0.001 for uint16, 1 for floats).
        inpaint : bool
            Fill missing pixels (required by thumbnails and gradients; leave True).

        Raises
        ------
        DepthImageError
            Wrong shape or dtype, no valid pixel, an empty or mismatched mask.
        IntrinsicsError
            Intrinsics missing or of another image size.
        CameraError
            ``T_world_camera`` is not a rigid transform.
        """
        start = time.perf_counter()
        if not isinstance(intrinsics, CameraIntrinsics):
            raise IntrinsicsError(
                f"camera intrinsics are required (a CameraIntrinsics), got "
                f"{type(intrinsics).__name__}"
            )
        if depth_scale is not None and not (np.isfinite(depth_scale) and depth_scale > 0):
            raise DepthImageError(f"depth_scale must be > 0 meters per unit, got {depth_scale}")
        meters = _to_meters(depth, depth_scale)
        if meters.shape != intrinsics.shape:
            raise IntrinsicsError(
                f"depth image has shape {meters.shape} but the intrinsics ({intrinsics.frame!r}) "
                f"are for (height, width) = {intrinsics.shape}"
            )
        missing = meters == 0
        if missing.all():
            raise DepthImageError(
                "depth image has no valid pixel (all zero, NaN or negative): nothing to plan on"
            )
        mask = None
        if segmask is not None:
            mask = as_segmask(segmask, meters.shape)
            if not mask.any():
                raise DepthImageError("segmask selects no pixel: nothing to grasp")
            if missing[mask].all():
                raise DepthImageError("every pixel of the segmask is missing in the depth image")
        pose = None
        if T_world_camera is not None:
            pose = np.asarray(T_world_camera, dtype=np.float64)
            if pose.shape != (4, 4) or not bool(is_rigid_transform(pose)):
                raise CameraError(
                    f"T_world_camera must be a finite (4, 4) rigid transform, got shape "
                    f"{pose.shape}"
                )
        filled = inpaint_depth(meters) if inpaint and missing.any() else meters
        return cls(filled, intrinsics, mask, pose, missing, time.perf_counter() - start)

    @property
    def shape(self) -> tuple[int, int]:
        """``(H, W)``."""
        return self.depth.shape

    @cached_property
    def points(self) -> NDArray[np.float64]:
        """(H, W, 3) float64 camera-frame points of every pixel, meters."""
        return self.intrinsics.deproject_image(self.depth)

    @cached_property
    def object_mask(self) -> NDArray[np.bool_]:
        """(H, W) bool: the segmask, or the pixels nearer than the background.

        Without a segmask the background is the 90th percentile of the depths (a table
        filling most of the view) and the object is every pixel 1 cm nearer than it; if
        that is empty, every pixel.
        """
        if self.segmask is not None:
            return self.segmask
        valid = ~self.missing if self.missing is not None else np.ones(self.shape, bool)
        background = np.percentile(self.depth[valid], _BACKGROUND_PERCENTILE)
        mask = valid & (self.depth < background - _BACKGROUND_MARGIN)
        return mask if mask.any() else valid

    @cached_property
    def support_plane(self) -> NDArray[np.float64] | None:
        """(4,) ``(n, d)``: the plane the objects stand on, camera frame, or None.

        ``points @ n + d`` is the height above it (m); ``n`` is a unit normal towards the
        camera. With a camera pose it is the table z = 0. Without one it is fit to the
        measured pixels outside :attr:`object_mask` (RANSAC over at most
        ``_PLANE_POINTS`` of them, seeded so the fit is reproducible, inliers within
        ``_PLANE_INLIER`` m, then least squares on the inliers); None when fewer than
        ``_PLANE_MIN_INLIERS`` pixels agree on a plane.
        """
        if self.T_world_camera is not None:
            T = self.T_world_camera  # world z of a camera point: T[2, :3] @ p + T[2, 3]
            return np.array([*T[2, :3], T[2, 3]], dtype=np.float64)
        background = ~self.object_mask
        if self.missing is not None:
            background &= ~self.missing
        index = np.flatnonzero(background)
        if len(index) < _PLANE_MIN_INLIERS:
            return None
        rng = np.random.default_rng(0)
        if len(index) > _PLANE_POINTS:
            index = index[np.sort(rng.choice(len(index), _PLANE_POINTS, replace=False))]
        rows, cols = np.unravel_index(index, self.shape)
        pixels = np.stack([cols, rows], axis=-1).astype(np.float64)
        points = self.intrinsics.deproject(pixels, self.depth[rows, cols].astype(np.float64))
        triples = points[rng.integers(len(points), size=(_PLANE_TRIALS, 3))]
        normals = np.cross(triples[:, 1] - triples[:, 0], triples[:, 2] - triples[:, 0])
        length = np.linalg.norm(normals, axis=-1)
        ok = length > 1e-12
        if not ok.any():
            return None
        normals = normals[ok] / length[ok, None]
        offsets = -np.sum(normals * triples[ok, 0], axis=-1)
        inliers = np.abs(points @ normals.T + offsets) < _PLANE_INLIER  # (P, trials)
        best = inliers[:, int(np.argmax(inliers.sum(axis=0)))]
        if best.sum() < min(_PLANE_MIN_INLIERS, len(points)):
            return None
        chosen = points[best]
        center = chosen.mean(axis=0)
        normal = np.linalg.svd(chosen - center, full_matrices=False)[2][-1]
        d = -float(normal @ center)
        if d < 0:  # the camera (origin) is above the plane: height of the origin is d > 0
            normal, d = -normal, -d
        return np.array([*normal, d], dtype=np.float64)

    @cached_property
    def _obstacle_cache(self) -> dict:
        return {}

    def obstacle_points(self, table_band: float, stride: int) -> NDArray[np.float32]:
        """(H', W', 3) float32 camera-frame points on a ``stride`` pixel grid, read-only.

        NaN where a point lies less than ``table_band`` m above :attr:`support_plane` (no
        band for 0 or without a plane). Cached per ``(table_band, stride)``: the collision
        checks of one plan share it.

        Parameters
        ----------
        table_band : float
            Height above the support plane below which points are dropped (NaN), meters;
            0 keeps every point.
        stride : int
            Pixel step of the grid (rows and columns ``0, stride, 2 stride, ...``).

        Returns
        -------
        (H', W', 3) float32
            Read-only deprojected points of the (inpainted) depth image, meters, camera
            frame; H' = ceil(H / stride), W' = ceil(W / stride).
        """
        key = (float(table_band), int(stride))
        cache = self._obstacle_cache
        if key not in cache:
            rows, cols = np.mgrid[0 : self.shape[0] : stride, 0 : self.shape[1] : stride]
            pixels = np.stack([cols, rows], axis=-1).astype(np.float64)
            depth = self.depth[::stride, ::stride].astype(np.float64)
            grid = self.intrinsics.deproject(pixels, depth)  # = points[::stride, ::stride]
            points = grid.astype(np.float32)
            plane = self.support_plane if table_band > 0 else None
            if plane is not None:
                points[grid @ plane[:3] + plane[3] < table_band] = np.nan  # NaN stays NaN
            points.flags.writeable = False
            cache[key] = points
        return cache[key]

    @cached_property
    def mask_centroid(self) -> NDArray[np.float64]:
        """(2,) float64 mean pixel ``(u, v)`` of :attr:`object_mask`."""
        rows, cols = np.nonzero(self.object_mask)
        return np.array([cols.mean(), rows.mean()])

    def pixel_values(self, image: NDArray, centers: ArrayLike) -> NDArray:
        """Values of an (H, W) image at the nearest pixels of (N, 2) ``(u, v)``, clipped.

        Parameters
        ----------
        image : (H, W) array
            Any per-pixel map of this observation's shape (depth, mask, labels, ...).
        centers : (N, 2) float
            Pixels (u, v) = (column, row), image pixels; rounded to the nearest pixel and
            clipped to the image.

        Returns
        -------
        (N,) array
            ``image[v, u]``, of ``image``'s dtype.
        """
        c = np.asarray(centers, dtype=np.float64).reshape(-1, 2)
        height, width = self.shape
        col = np.clip(np.floor(c[:, 0] + 0.5), 0, width - 1).astype(np.intp)
        row = np.clip(np.floor(c[:, 1] + 0.5), 0, height - 1).astype(np.intp)
        return image[row, col]

    def derived(self, key, make):
        """A value computed from this (immutable) observation once, by ``make()``, per key.

        For the samplers' per-image maps (dilations, component labels, regions), which every
        CEM iteration would otherwise recompute. Arrays are returned read-only.

        Parameters
        ----------
        key : hashable
            Names the value (e.g. ``("suction_region", config)``).
        make : callable
            ``make() -> value``, called only the first time ``key`` is asked for.

        Returns
        -------
        object
            The cached value; a numpy array is made read-only.
        """
        cache = self.__dict__.setdefault("_derived", {})
        if key not in cache:
            value = make()
            if isinstance(value, np.ndarray):
                value.flags.writeable = False
            cache[key] = value
        return cache[key]

    def near_missing(self, radius_px: int) -> NDArray[np.bool_] | None:
        """(H, W) bool: pixels within a ``2 radius_px + 1`` square of a missing pixel.

        None when no pixel is missing. Cached per radius.
        """
        if self.missing is None or not self.missing.any():
            return None

        def make():
            import cv2

            size = 2 * radius_px + 1
            kernel = np.ones((size, size), np.uint8)
            return cv2.dilate(self.missing.astype(np.uint8), kernel) > 0

        return self.derived(("near_missing", radius_px), make)

    def mask_components(self, grow_px: int = 0) -> NDArray[np.int32]:
        """(H, W) int32: 8-connected component labels of :attr:`object_mask` (0: none).

        With ``grow_px``, a pixel outside the mask within that many pixels (square window) of
        a component takes its label (the largest label where several meet). Cached.
        """

        def make():
            import cv2

            _, labels = cv2.connectedComponents(self.object_mask.astype(np.uint8), connectivity=8)
            labels = labels.astype(np.int32)
            if grow_px:
                size = 2 * grow_px + 1
                kernel = np.ones((size, size), np.uint8)
                grown = cv2.dilate(labels.astype(np.float32), kernel).astype(np.int32)
                labels = np.where(labels > 0, labels, grown)
            return labels

        return self.derived(("mask_components", grow_px), make)

    def in_mask(self, centers: ArrayLike) -> NDArray[np.bool_]:
        """(N,) bool: ``(u, v)`` centers inside the image and the segmask (if any)."""
        c = np.asarray(centers, dtype=np.float64).reshape(-1, 2)
        height, width = self.shape
        inside = (c[:, 0] > -0.5) & (c[:, 0] < width - 0.5) & (c[:, 1] > -0.5)
        inside &= c[:, 1] < height - 0.5
        if self.segmask is None:
            return inside
        return inside & self.pixel_values(self.segmask, c)

    def table_depths(self, centers: ArrayLike) -> NDArray[np.float64] | None:
        """(N,) camera depth where the rays through ``(u, v)`` meet the table z = 0.

        None without a camera pose; ``inf`` for rays that never meet the table.
        """
        if self.T_world_camera is None:
            return None
        rays = self.intrinsics.deproject(np.asarray(centers, dtype=np.float64), 1.0)
        rays_z = rays @ self.T_world_camera[2, :3]
        height = self.T_world_camera[2, 3]
        with np.errstate(divide="ignore"):
            t = np.where(rays_z < 0, -height / np.where(rays_z < 0, rays_z, -1.0), np.inf)
        return t
