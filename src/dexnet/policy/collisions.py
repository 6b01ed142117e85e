"""Pruning parallel-jaw candidates whose gripper would hit the observed point cloud.

The Dex-Net 2.0 planner executes the most robust grasp that is collision-free [4.3]; the
GQ-CNN's most common confident failures were collisions with the object (Fig. 4.10), and the
thesis proposes "analytic methods to prune grasps in collision". This is that check, made on
the observation alone (no object model):

* The gripper is its three boxes in the grasp frame (fingers at the opening width and the
  palm, :meth:`ParallelJawGripper.collision_boxes`). It reaches the grasp along +z, so each
  box sweeps the prism behind it: every observed point inside a box's footprint (x, y) that
  lies before the box's front face (z) is in the way.
* A point also counts when it lies less than ``clearance`` m behind a front face, so grasps
  that would graze a surface within the sensor noise are pruned too.
* Points less than ``table_band`` above the support plane are not obstacles
  (:attr:`Observation.support_plane`: the table z = 0 with a camera pose, else a plane fit to
  the background): :func:`dexnet.policy.sampling.depth_limits` keeps the pads above the
  surface under the jaw tips, whereas noisy table pixels would prune every grasp of a flat
  object.
* Pixels are used on a grid of ``stride`` (every pixel for 1); missing pixels are ignored.

Before this check the sampler only limited the grasp depth by the surface under a 1 cm square
under each jaw tip; the palm (2 cm behind the closing line for the YuMi) and the fingers'
full 2 cm width were unchecked, and in the tabletop benchmark most confident GQ-CNN failures
were the palm touching the top of the object by 0.3-6 mm.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from dexnet.policy.candidates import ParallelJawCandidates
from dexnet.policy.config import AntipodalSamplerConfig
from dexnet.policy.observation import Observation

__all__ = ["clear_indices", "colliding", "collision_free", "gripper_collisions"]

#: Candidates are checked in chunks of this many, bounding the (chunk, window) point arrays.
_CHUNK = 128


def _obstacle_points(observation: Observation, table_band: float, stride: int):
    """(H', W', 3) camera-frame points on the ``stride`` grid, NaN where not an obstacle."""
    points = observation.points[::stride, ::stride].copy()
    plane = observation.support_plane if table_band > 0 else None
    if plane is not None:
        height = points @ plane[:3] + plane[3]  # NaN stays NaN
        points[height < table_band] = np.nan
    return points


def gripper_collisions(
    observation: Observation,
    poses: NDArray[np.float64],
    gripper,
    clearance: float = 0.0,
    table_band: float = 0.005,
    stride: int = 2,
) -> NDArray[np.bool_]:
    """(N,) True where the open gripper, approaching along its z, would hit the point cloud.

    Parameters
    ----------
    observation : Observation
        Depth image (meters; missing pixels already inpainted), intrinsics, support plane.
    poses : (N, 4, 4) float
        ``T_camera_grasp`` of the candidates (OpenCV camera frame, meters; z = approach).
    gripper : ParallelJawGripper
        Its :meth:`collision_boxes` at ``max_width`` (the jaws approach fully open).
    clearance : float
        Points less than this far behind a box's front face also count, meters.
    table_band : float
        Points lower than this above the support plane are ignored, meters (0: none).
    stride : int
        Pixel grid step of the point cloud used.

    Notes
    -----
    Each candidate looks at the points of a square pixel window that holds the boxes'
    footprint at the nearest observed depth; points are moved into the grasp frame in float32
    (sub-micrometer at these ranges), and only those before the farthest front face are
    tested against the boxes.
    """
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 4, 4)
    n = len(poses)
    hit = np.zeros(n, dtype=bool)
    points = _obstacle_points(observation, table_band, stride) if n else None
    if n == 0 or not np.isfinite(points[..., 2]).any():
        return hit
    boxes = gripper.collision_boxes(gripper.max_width, swept=False)
    centers = np.array([b.center for b in boxes])
    half = 0.5 * np.array([b.size for b in boxes])
    lo = (centers[:, :2] - half[:, :2]).astype(np.float32)  # (B, 2) footprint, grasp x, y
    hi = (centers[:, :2] + half[:, :2]).astype(np.float32)
    front = (centers[:, 2] + half[:, 2] + clearance).astype(np.float32)  # (B,) hit if z < front
    corner = np.maximum(np.abs(lo), np.abs(hi))
    reach = float(np.max(np.hypot(corner[:, 0], corner[:, 1])))
    intr = observation.intrinsics
    nearest = float(np.nanmin(points[..., 2]))
    radius = math.ceil(reach * max(intr.fx, intr.fy) / nearest / stride) + 1
    offsets = np.arange(-radius, radius + 1)
    rows, cols = points.shape[:2]
    points = points.astype(np.float32)
    grid = np.floor(intr.project(poses[:, :3, 3]) / stride + 0.5).astype(np.intp)  # (col, row)
    rotations = poses[:, :3, :3].astype(np.float32)
    origins = poses[:, :3, 3].astype(np.float32)
    farthest = float(front.max())
    for start in range(0, n, _CHUNK):
        sl = slice(start, min(start + _CHUNK, n))
        r = np.clip(grid[sl, 1, None, None] + offsets[None, :, None], 0, rows - 1)
        c = np.clip(grid[sl, 0, None, None] + offsets[None, None, :], 0, cols - 1)
        p = points[r, c].reshape(len(r), -1, 3) - origins[sl, None, :]
        local = np.matmul(p, rotations[sl])  # row-wise R^T (p - t): grasp frame
        i, k = np.nonzero(local[..., 2] < farthest)  # NaN compares False: missing never hits
        x, y, z = local[i, k, 0], local[i, k, 1], local[i, k, 2]
        inside = np.zeros(len(i), dtype=bool)
        for b in range(len(boxes)):
            inside |= (
                (x > lo[b, 0]) & (x < hi[b, 0]) & (y > lo[b, 1]) & (y < hi[b, 1]) & (z < front[b])
            )
        hit[start + i[inside]] = True
    return hit


def colliding(
    observation: Observation,
    candidates: ParallelJawCandidates,
    gripper,
    config: AntipodalSamplerConfig,
) -> NDArray[np.bool_]:
    """(N,) :func:`gripper_collisions` of candidates with ``config``'s settings.

    All False when ``gripper`` is None or ``config.collision_clearance`` is None (check off).
    """
    if gripper is None or config.collision_clearance is None or len(candidates) == 0:
        return np.zeros(len(candidates), dtype=bool)
    return gripper_collisions(
        observation,
        candidates.grasps.poses(observation.intrinsics)[0],
        gripper,
        config.collision_clearance,
        config.collision_table_band,
        config.collision_stride,
    )


def clear_indices(
    observation: Observation,
    candidates: ParallelJawCandidates,
    gripper,
    config: AntipodalSamplerConfig,
    count: int | None = None,
) -> NDArray[np.intp]:
    """Ascending indices of the first ``count`` candidates that are not :func:`colliding`.

    Candidates are checked in blocks in their order and checking stops once ``count`` are
    clear, so taking the first few of a long, randomly ordered set costs few checks. All
    clear ones when ``count`` is None.
    """
    n = len(candidates)
    if gripper is None or config.collision_clearance is None:
        return np.arange(n if count is None else min(count, n))
    if count is None:
        return np.flatnonzero(~colliding(observation, candidates, gripper, config))
    clear, found, block = [], 0, max(_CHUNK, 2 * count)
    for start in range(0, n, block):
        index = np.arange(start, min(start + block, n))
        ok = index[~colliding(observation, candidates.subset(index), gripper, config)]
        clear.append(ok[: count - found])
        found += len(clear[-1])
        if found >= count:
            break
    return np.concatenate(clear) if clear else np.zeros(0, dtype=np.intp)


def collision_free(
    observation: Observation,
    candidates: ParallelJawCandidates,
    gripper,
    config: AntipodalSamplerConfig,
    count: int | None = None,
) -> ParallelJawCandidates:
    """The first ``count`` (all if None) candidates that are not :func:`colliding`, in order."""
    return candidates.subset(clear_indices(observation, candidates, gripper, config, count))
