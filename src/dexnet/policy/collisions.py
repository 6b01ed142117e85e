"""Pruning parallel-jaw candidates whose gripper would hit the observed point cloud.

The Dex-Net 2.0 planner executes the most robust grasp that is collision-free [4.3]. Among
the GQ-CNN's failures were collisions with the object misclassified as robust (4.4.9,
Fig. 4.10), and the thesis proposes "analytic methods to prune grasps in collision". This is
that check, made on the observation alone (no object model):

* The gripper is its three boxes in the grasp frame (fingers at the opening width and the
  palm, :meth:`ParallelJawGripper.collision_boxes`). It reaches the grasp along +z, so each
  box sweeps the prism behind it: every observed point inside a box's footprint (x, y) that
  lies before the box's front face (z) is in the way.
* A point also counts when it lies less than ``clearance`` m behind a front face, so grasps
  that would graze a surface within the sensor noise are pruned too.
* Points less than ``table_band`` above the support plane are not obstacles
  (:attr:`Observation.support_plane`: the table z = 0 with a camera pose, else a plane fit to
  the background): :func:`dexnet.policy.image_samplers.depth_limits` keeps the pads above the
  surface under the jaw tips, whereas noisy table pixels would prune every grasp of a flat
  object.
* Pixels are used on a grid of ``stride`` (every pixel for 1); missing pixels count at the
  depth :meth:`Observation.create` inpainted for them.

Before this check the sampler only limited the grasp depth by the surface under a 1 cm square
under each jaw tip; the palm (2 cm behind the closing line for the YuMi) and the fingers'
full 2 cm width were unchecked, and in the tabletop benchmark most confident GQ-CNN failures
were the palm touching the top of the object by 0.3-6 mm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dexnet.policy.candidates import ParallelJawCandidates
from dexnet.policy.config import AntipodalSamplerConfig
from dexnet.policy.observation import Observation

__all__ = [
    "clear_indices",
    "colliding",
    "collision_free",
    "contacts_supported",
    "gripper_collisions",
]

#: Candidates are checked in chunks of this many, bounding the (chunk, window) point arrays.
_CHUNK = 128
#: :func:`clear_indices` checks at least this many candidates per block.
_MIN_BLOCK = 32


@dataclass(frozen=True)
class _Cloud:
    """Obstacle points and box geometry prepared once for many pose checks."""

    points: NDArray[np.float32]  # (H', W', 3) camera frame on the stride grid, NaN: none
    stride: int
    intrinsics: object
    nearest: float  # smallest camera depth of an obstacle point, m
    corners: NDArray[np.float64]  # (4, 2) corners of the boxes' joint footprint, grasp x, y
    lo: NDArray[np.float32]  # (B, 2) box footprints in grasp x, y
    hi: NDArray[np.float32]
    front: NDArray[np.float32]  # (B,) a point hits box b if its grasp z < front[b]


def _prepare(observation: Observation, gripper, clearance, table_band, stride) -> _Cloud | None:
    """The :class:`_Cloud` of an observation, or None if no pixel is an obstacle."""
    points = observation.obstacle_points(table_band, stride)
    finite = np.isfinite(points[..., 2])
    if not finite.any():
        return None
    boxes = gripper.collision_boxes(gripper.max_width, swept=False)
    centers = np.array([b.center for b in boxes])
    half = 0.5 * np.array([b.size for b in boxes])
    lo, hi = centers[:, :2] - half[:, :2], centers[:, :2] + half[:, :2]
    x0, y0 = lo.min(axis=0)
    x1, y1 = hi.max(axis=0)
    return _Cloud(
        points,
        stride,
        observation.intrinsics,
        float(points[..., 2][finite].min()),
        np.array([[x0, y0], [x0, y1], [x1, y0], [x1, y1]]),
        lo.astype(np.float32),
        hi.astype(np.float32),
        (centers[:, 2] + half[:, 2] + clearance).astype(np.float32),
    )


def _windows(cloud: _Cloud, poses: NDArray[np.float64]):
    """Grid windows holding each swept footprint's image: (N, 2) centers, (N, 2) half sizes.

    The part of the swept prism that can meet an obstacle runs from the nearest obstacle
    depth to the farthest front face; its image is inside the box around the projections
    of its 8 corners (it is convex). Off the optical axis a near slice of the prism projects
    farther out than the grasp center's own depth, so this matters for tall objects near the
    image border.
    """
    R, t = poses[:, :3, :3], poses[:, :3, 3]
    toward = np.maximum(R[:, 2, 2], 0.2)  # camera z per unit of approach (1 for planar)
    z_near = np.minimum((cloud.nearest - t[:, 2]) / toward, 0.0)  # grasp z at the nearest depth
    local = np.empty((len(poses), 8, 3))  # prism corners, grasp frame
    local[:, :, :2] = np.tile(cloud.corners, (2, 1))
    local[:, :4, 2] = z_near[:, None]
    local[:, 4:, 2] = float(cloud.front.max())
    camera = np.einsum("nij,nkj->nki", R, local) + t[:, None, :]
    camera[..., 2] = np.maximum(camera[..., 2], 1e-3)  # in front of the camera
    pixels = cloud.intrinsics.project(camera) / cloud.stride  # (N, 8, 2) grid units
    low, high = pixels.min(axis=1), pixels.max(axis=1)
    center = np.floor(0.5 * (low + high) + 0.5).astype(np.intp)
    half = np.ceil(0.5 * (high - low)).astype(np.intp) + 1
    return center, half


def _hits(cloud: _Cloud, poses: NDArray[np.float64]) -> NDArray[np.bool_]:
    """(N,) pose checks against a prepared cloud (see :func:`gripper_collisions`)."""
    n = len(poses)
    hit = np.zeros(n, dtype=bool)
    if n == 0:
        return hit
    rows, cols = cloud.points.shape[:2]
    center, half = _windows(cloud, poses)
    rotations = poses[:, :3, :3].astype(np.float32)
    origins = poses[:, :3, 3].astype(np.float32)
    lo, hi, front = cloud.lo, cloud.hi, cloud.front
    farthest = float(front.max())
    for start in range(0, n, _CHUNK):
        sl = slice(start, min(start + _CHUNK, n))
        reach_c, reach_r = half[sl].max(axis=0)
        dr, dc = np.arange(-reach_r, reach_r + 1), np.arange(-reach_c, reach_c + 1)
        r = np.clip(center[sl, 1, None, None] + dr[None, :, None], 0, rows - 1)
        c = np.clip(center[sl, 0, None, None] + dc[None, None, :], 0, cols - 1)
        p = cloud.points[r, c].reshape(len(r), -1, 3) - origins[sl, None, :]
        local = np.matmul(p, rotations[sl])  # row-wise R^T (p - t): grasp frame
        i, k = np.nonzero(local[..., 2] < farthest)  # NaN (table band) compares False
        x, y, z = local[i, k, 0], local[i, k, 1], local[i, k, 2]
        inside = np.zeros(len(i), dtype=bool)
        for b in range(len(front)):
            inside |= (
                (x > lo[b, 0]) & (x < hi[b, 0]) & (y > lo[b, 1]) & (y < hi[b, 1]) & (z < front[b])
            )
        hit[start + i[inside]] = True
    return hit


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
    if len(poses) == 0:
        return np.zeros(0, dtype=bool)
    cloud = _prepare(observation, gripper, clearance, table_band, stride)
    return np.zeros(len(poses), dtype=bool) if cloud is None else _hits(cloud, poses)


def _cloud_for(observation, gripper, config) -> _Cloud | None:
    return _prepare(
        observation,
        gripper,
        config.collision_clearance,
        config.collision_table_band,
        config.collision_stride,
    )


def colliding(
    observation: Observation,
    candidates: ParallelJawCandidates,
    gripper,
    config: AntipodalSamplerConfig,
) -> NDArray[np.bool_]:
    """(N,) :func:`gripper_collisions` of candidates with ``config``'s settings.

    All False when ``gripper`` is None or ``config.collision_clearance`` is None (check off).

    Parameters
    ----------
    observation : Observation
        Depth image (meters, camera frame; missing pixels inpainted), intrinsics, support
        plane.
    candidates : ParallelJawCandidates
        N candidates: center pixels (u, v), axis angles (radians), depths (meters), open-jaw
        widths (pixels).
    gripper : ParallelJawGripper or None
        Its :meth:`collision_boxes` at ``max_width`` (meters); None turns the check off.
    config : AntipodalSamplerConfig
        ``collision_clearance`` (meters; None turns the check off), ``collision_table_band``
        (meters) and ``collision_stride`` (pixels).

    Returns
    -------
    (N,) bool
        True where the open gripper at the candidate's ``T_camera_grasp`` would hit the
        observed point cloud.
    """
    n = len(candidates)
    if gripper is None or config.collision_clearance is None or n == 0:
        return np.zeros(n, dtype=bool)
    cloud = _cloud_for(observation, gripper, config)
    if cloud is None:
        return np.zeros(n, dtype=bool)
    return _hits(cloud, candidates.grasps.poses(observation.intrinsics)[0])


def contacts_supported(
    observation: Observation, candidates: ParallelJawCandidates, config: AntipodalSamplerConfig
) -> NDArray[np.bool_]:
    """(N,) bool: both jaw contacts lie on measured depth of one object.

    Walking in from each open jaw tip along the grasp axis (0.5 px steps), a jaw's contact is
    the first pixel whose (inpainted) depth is at most the grasp depth, where the fingertip
    meets a surface. A contact within ``config.measured_contact_px`` pixels of a pixel
    missing before inpainting is on invented depth; with ``config.contact_mask_px`` set, both
    contacts must be within that many pixels of one connected component of the object mask
    (a jaw that first meets the bin wall, the table or a neighbour pinches the wrong thing:
    the plate-lip grasp of issue 23). With ``config.jaw_gap`` set, no run of pixels at least
    ``config.jaw_gap_px`` long between the contacts lies more than ``jaw_gap`` below the
    fingertips: the jaws would close over a hollow, on two objects side by side (clutter
    masks join them) or a rim and what lies beyond it. Candidates whose jaws reach no
    surface pass (left to the depth and collision checks).

    Parameters
    ----------
    observation : Observation
        Depth image (meters, camera frame; missing pixels inpainted), intrinsics, support
        plane.
    candidates : ParallelJawCandidates
        N candidates: center pixels (u, v), axis angles (radians), depths (meters), open-jaw
        widths (pixels).
    config : AntipodalSamplerConfig
        ``measured_contact_px``, ``contact_mask_px``, ``jaw_gap_px`` (pixels) and
        ``jaw_gap`` (meters); each None turns its test off.

    Returns
    -------
    (N,) bool
        True where both contacts pass every enabled test (or the jaws reach no surface).
    """
    n = len(candidates)
    missing = observation.missing
    check_missing = config.measured_contact_px is not None and missing is not None
    check_missing = check_missing and bool(missing.any())
    check_mask = config.contact_mask_px is not None
    if n == 0 or not (check_missing or check_mask or config.jaw_gap is not None):
        return np.ones(n, dtype=bool)
    g = candidates.grasps
    steps = max(2, int(np.ceil(2 * g.widths.max())) + 1)
    t = np.linspace(-0.5, 0.5, steps)[None, :] * g.widths[:, None]  # (N, K) px
    axis = np.stack([np.cos(g.angles), np.sin(g.angles)], axis=-1)
    pixels = np.floor(g.centers[:, None, :] + t[..., None] * axis[:, None, :] + 0.5).astype(int)
    height, width = observation.shape
    u = np.clip(pixels[..., 0], 0, width - 1)
    v = np.clip(pixels[..., 1], 0, height - 1)
    solid = observation.depth[v, u] <= g.depths[:, None]
    reached = solid.any(axis=1)
    rows = np.arange(n)
    first = np.argmax(solid, axis=1)
    last = steps - 1 - np.argmax(solid[:, ::-1], axis=1)
    ends = ((v[rows, first], u[rows, first]), (v[rows, last], u[rows, last]))
    ok = np.ones(n, dtype=bool)
    if config.jaw_gap is not None:  # no hollow between the contacts
        index = np.arange(steps)[None, :]
        inner = (index > first[:, None]) & (index < last[:, None])
        hollow = inner & (observation.depth[v, u] > g.depths[:, None] + config.jaw_gap)
        # a run of L samples spaced s apart spans between (L - 1) s and (L + 1) s: count the
        # longest, so that every hollow of jaw_gap_px or more is caught whatever the spacing
        spacing = g.widths / (steps - 1)
        ok &= (_longest_run(hollow) + 1) * spacing < config.jaw_gap_px
    if check_missing:
        near = observation.near_missing(config.measured_contact_px)
        ok &= ~(near[ends[0]] | near[ends[1]])
    if check_mask:
        labels = observation.mask_components(config.contact_mask_px)
        a, b = labels[ends[0]], labels[ends[1]]
        ok &= (a > 0) & (a == b)
    return ok | ~reached


def _longest_run(flags: NDArray[np.bool_]) -> NDArray[np.intp]:
    """(N,) length of the longest run of True in each row of (N, K) ``flags``."""
    n, k = flags.shape
    if k == 0:
        return np.zeros(n, dtype=np.intp)
    index = np.arange(k)
    last_false = np.maximum.accumulate(np.where(flags, -1, index), axis=1)
    return np.where(flags, index - last_false, 0).max(axis=1)


def clear_indices(
    observation: Observation,
    candidates: ParallelJawCandidates,
    gripper,
    config: AntipodalSamplerConfig,
    count: int | None = None,
) -> NDArray[np.intp]:
    """Ascending indices of the first ``count`` candidates that are supported and clear.

    Candidates whose jaw contacts are not on measured depth of one object
    (:func:`contacts_supported`) are skipped; the rest are checked in blocks, in their
    order, until ``count`` are not :func:`colliding`; each block is sized by the clear
    fraction seen so far, so taking the first few of a long, randomly ordered set checks
    about ``count / clear fraction`` of them. The answer does not depend on the blocks.
    All clear ones when ``count`` is None.

    Parameters
    ----------
    observation : Observation
        Depth image (meters, camera frame; missing pixels inpainted), intrinsics, support
        plane.
    candidates : ParallelJawCandidates
        N candidates: center pixels (u, v), axis angles (radians), depths (meters), open-jaw
        widths (pixels).
    gripper : ParallelJawGripper or None
        Its :meth:`collision_boxes` at ``max_width`` (meters); None turns the check off.
    config : AntipodalSamplerConfig
        ``collision_clearance`` (meters; None turns the check off), ``collision_table_band``
        (meters) and ``collision_stride`` (pixels).
        Also its contact-support settings (see :func:`contacts_supported`).
    count : int, optional
        How many clear candidates to find; None: all of them.

    Returns
    -------
    (M,) intp
        Ascending indices into ``candidates``, M ≤ ``count``.
    """
    measured = contacts_supported(observation, candidates, config)
    if not measured.all():
        keep = np.flatnonzero(measured)
        inner = clear_indices(observation, candidates.subset(keep), gripper, config, count)
        return keep[inner]
    n = len(candidates)
    if gripper is None or config.collision_clearance is None:
        return np.arange(n if count is None else min(count, n))
    if count is None:
        return np.flatnonzero(~colliding(observation, candidates, gripper, config))
    cloud = _cloud_for(observation, gripper, config) if n and count > 0 else None
    if cloud is None:
        return np.arange(min(count, n))
    clear, found, start, rate = [], 0, 0, 1.0
    while start < n and found < count:
        size = max(_MIN_BLOCK, math.ceil(1.2 * (count - found) / max(rate, 0.05)))
        index = np.arange(start, min(start + size, n))
        poses = candidates.subset(index).grasps.poses(observation.intrinsics)[0]
        ok = index[~_hits(cloud, poses)]
        clear.append(ok[: count - found])
        found += len(clear[-1])
        rate = max(len(ok), 1) / len(index)
        start += len(index)
    return np.concatenate(clear) if clear else np.zeros(0, dtype=np.intp)


def collision_free(
    observation: Observation,
    candidates: ParallelJawCandidates,
    gripper,
    config: AntipodalSamplerConfig,
    count: int | None = None,
) -> ParallelJawCandidates:
    """The first ``count`` (all if None) candidates that are not :func:`colliding`, in order.

    Candidates whose contacts are not supported (:func:`contacts_supported`) are dropped
    too; see :func:`clear_indices`.

    Parameters
    ----------
    observation : Observation
        Depth image (meters, camera frame; missing pixels inpainted), intrinsics, support
        plane.
    candidates : ParallelJawCandidates
        N candidates: center pixels (u, v), axis angles (radians), depths (meters), open-jaw
        widths (pixels).
    gripper : ParallelJawGripper or None
        Its :meth:`collision_boxes` at ``max_width`` (meters); None turns the check off.
    config : AntipodalSamplerConfig
        ``collision_clearance`` (meters; None turns the check off), ``collision_table_band``
        (meters) and ``collision_stride`` (pixels).
        Also its contact-support settings (see :func:`contacts_supported`).
    count : int, optional
        How many candidates to keep; None: every clear one.

    Returns
    -------
    ParallelJawCandidates
        The kept candidates, in their original order.
    """
    return candidates.subset(clear_indices(observation, candidates, gripper, config, count))
