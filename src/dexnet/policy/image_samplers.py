"""Grasp candidates from depth images: antipodal edge pairs [Alg. 1] and suction points.

Antipodal pairs (Algorithm 1 with the refinements of the original gqcnn sampler):

1. smooth the depth image (Gaussian, σ px), downsample it (area average), and mark edges
   where the gradient magnitude exceeds ``g`` meters per downsampled pixel. Algorithm 1
   writes ``G_x² + G_y² > g``; the original code thresholds the magnitude, and with
   g = 0.0025 only the magnitude (2.5 mm per pixel) finds object edges, so we follow it;
2. the outward normal of an edge pixel is its gradient direction (towards larger depth);
3. pairs of edge pixels within the gripper's reach are enumerated (:func:`pairs_within`), and
   pairs whose normals cannot both lie in friction cones of the largest μ are dropped:
   these steps only save draws (Algorithm 1 would reject such pairs anyway);
4. friction ramp: ``N`` pairs are drawn uniformly per μ and kept when both contacts lie
   in their cones (the original test: the angle between each normal and the line to the
   other contact is below atan μ); μ grows by δμ until ``M`` grasps are found;
5. each pair gives grasps at depths ``z₀ + offset`` for offsets from ``min_depth_offset``
   to ``max_depth_offset`` in steps of δh, where ``z₀`` is the nearest depth in a small
   window at the center (orig). A depth is kept while the jaw center stays above the
   surface under both open jaw tips (no finger would hit the table or a neighbour) and,
   with a camera pose, above the table (Algorithm 1's ``h > 0``);
6. given the gripper, grasps whose open fingers or palm, swept along the approach, would
   come within ``collision_clearance`` of the observed point cloud are dropped
   (:mod:`dexnet.policy.collisions`, the pruning of grasps in collision of 4.4.9).

Suction points: pixels of the mask drawn uniformly, approach = the inward normal of the
point cloud under the cup (a least-squares plane through the masked points within the cup
radius, :func:`plane_fit_normals`; or, ``normal_method='cross'``, the cross product of
central differences of the smoothed image), kept when it is within ``max_approach_angle``
of the optical axis.

Pixels are ``(u, v)`` = (column, row); depths camera-frame z in meters (DESIGN.md §3).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from dexnet.errors import ConfigError
from dexnet.policy.candidates import ParallelJawCandidates, SuctionCandidates, opening_pixels
from dexnet.policy.collisions import collision_free
from dexnet.policy.config import AntipodalSamplerConfig, SuctionSamplerConfig
from dexnet.policy.observation import Observation
from dexnet.render.image_grasps import ImageGraspBatch, ImageSuctionGraspBatch

__all__ = [
    "antipodal_candidates",
    "center_depths",
    "depth_edges",
    "depth_limits",
    "pairs_within",
    "plane_fit_normals",
    "suction_at",
    "suction_candidates",
    "suction_region",
    "surface_normals",
]

#: At most this many edge pixels enter the pair search (a uniform subset beyond): bounds
#: the pairs in large cluttered scenes without changing the pair distribution.
MAX_EDGE_PIXELS = 6000
#: Half size (m) of the patch under a jaw tip (a finger 1 cm thick, outside the opening)
#: whose nearest depth limits the grasp depth.
TIP_HALF_SIZE = 0.005


def _median(values: NDArray) -> float:
    """``float(np.median(values))`` of a non-empty 1-D array, without importing numpy.ma.

    np.median's NaN check imports numpy.ma on its first call (about 40 ms of a plan); the
    partition and the mean of the two middle values are np.median's own, so the value is the
    same bit for bit.
    """
    values = np.asarray(values, dtype=np.float64).reshape(-1)
    if not np.isfinite(values).all():
        return float(np.median(values))
    half = len(values) // 2
    if len(values) % 2:
        return float(np.partition(values, half)[half])
    low, high = np.partition(values, [half - 1, half])[half - 1 : half + 1]
    return float((low + high) / 2)


def _smooth(depth: NDArray[np.float32], sigma: float) -> NDArray[np.float32]:
    if sigma <= 0:
        return depth
    import cv2

    return cv2.GaussianBlur(depth, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE)


def _min_filter(depth: NDArray[np.float32], half: int) -> NDArray[np.float32]:
    if half <= 0:
        return depth
    import cv2

    kernel = np.ones((2 * half + 1, 2 * half + 1), np.uint8)
    return cv2.erode(depth, kernel, borderType=cv2.BORDER_REPLICATE)


def depth_edges(
    observation: Observation, config: AntipodalSamplerConfig
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Edge pixels and their outward image-plane normals (steps 1-2 of the module doc).

    Parameters
    ----------
    observation : Observation
        Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
    config : AntipodalSamplerConfig
        ``gaussian_sigma`` (pixels), ``downsample``, ``gradient_threshold`` (meters per
        downsampled pixel) and ``measured_contact_px`` (edges this near a missing pixel are
        dropped; None keeps them).

    Returns
    -------
    pixels : (E, 2) float64
        Full-resolution ``(u, v)`` of the downsampled edge pixels' centers, inside the
        segmask if there is one.
    normals : (E, 2) float64
        Unit gradient directions (towards larger depth).
    """
    import cv2

    depth = _smooth(observation.depth, config.gaussian_sigma)
    s = config.downsample
    height, width = depth.shape
    if s > 1:
        depth = cv2.resize(
            depth, (max(1, width // s), max(1, height // s)), interpolation=cv2.INTER_AREA
        )
    if min(depth.shape) < 2:
        return np.zeros((0, 2)), np.zeros((0, 2))
    grad_v, grad_u = np.gradient(depth.astype(np.float64))
    magnitude = np.hypot(grad_u, grad_v)
    rows, cols = np.nonzero(magnitude > config.gradient_threshold)
    pixels = np.stack([cols * s + 0.5 * (s - 1), rows * s + 0.5 * (s - 1)], axis=-1).astype(float)
    normals = np.stack([grad_u[rows, cols], grad_v[rows, cols]], axis=-1)
    normals /= magnitude[rows, cols, None]
    keep = observation.in_mask(pixels)
    near = None
    if config.measured_contact_px is not None:
        near = observation.near_missing(config.measured_contact_px)
    if near is not None:
        keep &= ~observation.pixel_values(near, pixels)
    return pixels[keep], normals[keep]


#: Forward neighbour cells (du, dv) of the pair search: with the cell itself, every pair of
#: cells that can hold points within the radius is visited once.
_FORWARD_CELLS = ((0, 1), (1, -1), (1, 0), (1, 1))


def pairs_within(points: NDArray, radius: float) -> NDArray[np.intp]:
    """(P, 2) index pairs ``i < j`` of (N, 2) points at most ``radius`` apart, sorted.

    The pairs of ``scipy.spatial.cKDTree.query_pairs`` (tests/policy check they are the
    same), in lexicographic order instead of the tree's traversal order, without importing
    scipy.spatial (0.45 s of a plan's start-up): points are bucketed into square cells of
    side ``radius``, and only points of the same or neighbouring cells are compared. A call
    costs about 2 ms on a single object's edges and 15 ms on a clutter image's (the tree's C
    loop: 1 and 6 ms), far less than the import it saves.

    Parameters
    ----------
    points : (N, 2) float
        Points in the plane, e.g. edge pixels (u, v), image pixels.
    radius : float
        Largest distance of a pair, in the units of ``points`` (pixels); pairs exactly
        ``radius`` apart are included.

    Returns
    -------
    (P, 2) intp
        Index pairs ``(i, j)`` with ``i < j``, in lexicographic order; empty for fewer than
        two points or ``radius`` ≤ 0.
    """
    points = np.asarray(points, dtype=np.float64)
    n = len(points)
    if n < 2 or not radius > 0:
        return np.zeros((0, 2), np.intp)
    cells = np.floor(points / radius).astype(np.int64)
    cells -= cells.min(axis=0)
    stride = int(cells[:, 1].max()) + 3  # neighbours of the last row never alias a real cell
    key = cells[:, 0] * stride + cells[:, 1]
    order = np.argsort(key, kind="stable")
    sorted_key = key[order]
    u, v = points[order, 0].copy(), points[order, 1].copy()  # contiguous, in cell order
    position = np.arange(n)
    firsts, lasts = [position + 1], [np.searchsorted(sorted_key, sorted_key, "right")]
    for du, dv in _FORWARD_CELLS:
        target = sorted_key + du * stride + dv
        firsts.append(np.searchsorted(sorted_key, target, "left"))
        lasts.append(np.searchsorted(sorted_key, target, "right"))
    first, last = np.concatenate(firsts), np.concatenate(lasts)
    counts = np.maximum(last - first, 0)
    left = np.repeat(np.tile(position, len(firsts)), counts)
    right = np.repeat(first - np.cumsum(counts) + counts, counts)
    right += np.arange(len(left))
    distance_2 = np.square(u[left] - u[right]) + np.square(v[left] - v[right])
    near = distance_2 <= radius * radius
    a, b = order[left[near]], order[right[near]]
    pair_key = np.sort(np.minimum(a, b) * n + np.maximum(a, b))  # unique: (i, j) in order
    return np.stack(np.divmod(pair_key, n), axis=1).astype(np.intp)


def _friction_levels(config: AntipodalSamplerConfig, friction_coef: float | None) -> list[float]:
    if friction_coef is not None:
        return [friction_coef]
    if config.friction_coef_step == 0:
        return [config.min_friction_coef]
    span = (config.max_friction_coef - config.min_friction_coef) / config.friction_coef_step
    count = math.floor(span + 1e-9) + 1
    return [config.min_friction_coef + i * config.friction_coef_step for i in range(count)]


def _empty_pj(opening: float) -> ParallelJawCandidates:
    empty = np.zeros(0)
    return ParallelJawCandidates(
        ImageGraspBatch(np.zeros((0, 2)), empty, empty, empty),
        opening,
        np.zeros((0, 2, 2)),
        np.zeros((0, 2, 2)),
    )


def antipodal_candidates(
    observation: Observation,
    opening: float,
    config: AntipodalSamplerConfig,
    rng: np.random.Generator,
    *,
    num_grasps: int | None = None,
    friction_coef: float | None = None,
    depth_offsets: list[float] | None = None,
    gripper=None,
) -> ParallelJawCandidates:
    """Antipodal parallel-jaw candidates of a depth image (see the module docstring).

    Parameters
    ----------
    observation : Observation
    opening : float
        Gripper opening (max width), meters: the widest contact pair and the jaw tips.
    config : AntipodalSamplerConfig
    rng : numpy.random.Generator
    num_grasps : int, optional
        Overrides ``config.num_grasps``.
    friction_coef : float, optional
        One fixed μ instead of the ramp (CEM's initial set [Alg. 2]).
    depth_offsets : list of float, optional
        Overrides the offsets below the center surface, meters.
    gripper : ParallelJawGripper, optional
        With it (and ``config.collision_clearance`` set), grasps whose open gripper would hit
        the observed point cloud are dropped before counting (step 6); its ``max_width``
        must be ``opening``.

    Returns
    -------
    ParallelJawCandidates
        In random order, pair-major (the depths of a pair are consecutive); may be empty.
    """
    wanted = config.num_grasps if num_grasps is None else num_grasps
    if gripper is not None and not math.isclose(gripper.max_width, opening):
        raise ConfigError(
            f"opening {opening} m differs from the gripper's max_width {gripper.max_width} m"
        )
    offsets = np.asarray(config.depth_offsets if depth_offsets is None else depth_offsets)
    intr = observation.intrinsics
    pixels, normals = depth_edges(observation, config)
    if len(pixels) > MAX_EDGE_PIXELS:
        pick = np.sort(rng.choice(len(pixels), MAX_EDGE_PIXELS, replace=False))
        pixels, normals = pixels[pick], normals[pick]
    if len(pixels) < 2:
        return _empty_pj(opening)
    focal = max(intr.fx, intr.fy)
    nearest = float(observation.depth[observation.object_mask].min())
    levels = _friction_levels(config, friction_coef)
    pairs = pairs_within(pixels, opening * focal / nearest)
    if len(pairs):
        widest = math.atan(max(levels))
        n1, n2 = normals[pairs[:, 0]], normals[pairs[:, 1]]
        pairs = pairs[np.sum(n1 * n2, axis=-1) < -math.cos(min(2 * widest, math.pi))]
    if len(pairs) == 0:
        return _empty_pj(opening)
    p1, p2 = pixels[pairs[:, 0]], pixels[pairs[:, 1]]
    n1, n2 = normals[pairs[:, 0]], normals[pairs[:, 1]]
    line = p1 - p2
    line /= np.linalg.norm(line, axis=-1, keepdims=True)
    cos_beta = np.minimum(np.sum(n1 * line, axis=-1), np.sum(n2 * -line, axis=-1))
    centers = 0.5 * (p1 + p2)
    z0 = center_depths(observation, config, centers)
    ends = intr.deproject(np.stack([p1, p2], axis=1), z0[:, None])
    height, width = observation.shape
    margin = config.min_dist_from_boundary
    feasible = np.linalg.norm(ends[:, 0] - ends[:, 1], axis=-1) <= opening
    feasible &= observation.in_mask(centers)
    feasible &= (centers[:, 0] >= margin) & (centers[:, 0] <= width - 1 - margin)
    feasible &= (centers[:, 1] >= margin) & (centers[:, 1] <= height - 1 - margin)
    pair_data = (p1, p2, n1, n2, centers, z0)
    feasible = np.flatnonzero(feasible)  # draws only among pairs that pass the fixed tests
    if len(feasible) == 0:
        return _empty_pj(opening)
    chosen = []
    found = 0
    accepted = np.zeros(len(pairs), bool)
    for mu in levels:
        pool = feasible[~accepted[feasible]]
        draws = rng.choice(pool, size=min(len(pool), config.samples_per_friction), replace=False)
        ok = draws[cos_beta[draws] > math.cos(math.atan(mu))]
        accepted[ok] = True
        if len(ok):
            batch = _with_depths(observation, opening, config, offsets, [x[ok] for x in pair_data])
            batch = collision_free(observation, batch, gripper, config, wanted - found)
            chosen.append(batch)
            found += len(batch)
        if found >= wanted:
            break
    if not chosen:
        return _empty_pj(opening)
    merged = ParallelJawCandidates.concatenate(chosen)
    return merged.subset(np.arange(min(wanted, len(merged))))


def center_depths(
    observation: Observation, config: AntipodalSamplerConfig, centers: NDArray
) -> NDArray[np.float64]:
    """(N,) nearest depth (m) in the ``center_window`` around (N, 2) centers ``(u, v)``.

    Parameters
    ----------
    observation : Observation
        Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
    config : AntipodalSamplerConfig
        ``center_window``: half size of the square window, pixels.
    centers : (N, 2) float
        Grasp center pixels (u, v), image pixels (rounded to the nearest pixel, clipped to
        the image).

    Returns
    -------
    (N,) float64
        Smallest camera-frame z in each window, meters.
    """
    near = _min_filter(observation.depth, config.center_window)
    return observation.pixel_values(near, centers).astype(np.float64)


def depth_limits(
    observation: Observation,
    opening: float,
    config: AntipodalSamplerConfig,
    centers: NDArray,
    angles: NDArray,
    z0: NDArray,
) -> NDArray[np.float64]:
    """(N,) deepest allowed grasp depth (m): the pads above the surface under both jaw tips.

    The tips are the patches ``[opening/2, opening/2 + 2 TIP_HALF_SIZE]`` from the center
    along the axis on both sides (the fingers stand outside the opening). The pads reach
    ``config.tip_extension`` past the closing line, so the grasp depth stays that much (plus
    ``finger_clearance``) above the nearest surface under the tips and, with a camera pose,
    ``tip_extension`` above the table.

    Parameters
    ----------
    observation : Observation
        Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
        With a camera pose (``T_world_camera``) the table z = 0 also limits the depth.
    opening : float
        Gripper opening (max width), meters.
    config : AntipodalSamplerConfig
        ``tip_extension`` and ``finger_clearance``, meters.
    centers : (N, 2) float
        Grasp center pixels (u, v), image pixels.
    angles : (N,) float
        Axis angles from +u towards +v, radians.
    z0 : (N,) float
        Surface depth at the centers (:func:`center_depths`), camera-frame z, meters: the
        depth at which the opening is projected; their median sets the tip patch size.

    Returns
    -------
    (N,) float64
        Deepest allowed grasp depth (camera-frame z of the jaw center), meters.
    """
    intr = observation.intrinsics
    if len(centers) == 0:
        return np.zeros(0)
    half_tip = max(1, round(TIP_HALF_SIZE * max(intr.fx, intr.fy) / _median(z0)))
    tip_surface = _min_filter(observation.depth, half_tip)
    reach = (0.5 * opening_pixels(angles, z0, opening, intr) + half_tip)[:, None]
    direction = np.stack([np.cos(angles), np.sin(angles)], axis=-1)
    tips = [
        observation.pixel_values(tip_surface, centers + sign * reach * direction)
        for sign in (-1, 1)
    ]
    limit = np.minimum(tips[0], tips[1]).astype(np.float64) - config.finger_clearance
    table = observation.table_depths(centers)
    if table is not None:
        limit = np.minimum(limit, table)
    return limit - config.tip_extension


def _with_depths(obs, opening, config, offsets, pair_data) -> ParallelJawCandidates:
    """Grasps of pairs at the depths allowed by :func:`depth_limits`.

    A pair none of whose offsets fits (an object not much taller than the pads' reach) gets
    one grasp at the deepest allowed depth, if that is below its center surface.
    """
    p1, p2, n1, n2, centers, z0 = pair_data
    axis = p2 - p1
    angles = np.arctan2(axis[:, 1], axis[:, 0])
    angles = (angles + 0.5 * np.pi) % np.pi - 0.5 * np.pi
    limit = depth_limits(obs, opening, config, centers, angles, z0)
    depths = z0[:, None] + offsets[None, :]
    fits = depths <= limit[:, None]
    shallow = ~fits.any(axis=1) & (limit > z0)
    depths = np.concatenate([depths, limit[:, None]], axis=1)
    pair, level = np.nonzero(np.concatenate([fits, shallow[:, None]], axis=1))
    d = depths[pair, level]
    a = angles[pair]
    grasps = ImageGraspBatch(centers[pair], a, d, opening_pixels(a, d, opening, obs.intrinsics))
    contacts = np.stack([p1[pair], p2[pair]], axis=1)
    normals = np.stack([n1[pair], n2[pair]], axis=1)
    return ParallelJawCandidates(grasps, opening, contacts, normals)


def surface_normals(
    observation: Observation, pixels: NDArray, depth: NDArray[np.float32], window: int
) -> NDArray[np.float64]:
    """(N, 3) unit outward normals (towards the camera) at integer pixels ``(u, v)``.

    Cross product of the central differences of the deprojected ``depth`` image over
    ``window`` pixels (clipped at the border), camera frame.

    Parameters
    ----------
    observation : Observation
        Supplies the intrinsics (pixels).
    pixels : (N, 2) int
        Pixels (u, v), image pixels (truncated to integers).
    depth : (H, W) float32
        Depth image to differentiate (e.g. the smoothed observation depth), camera-frame z,
        meters.
    window : int
        Half span of the central differences, pixels.

    Returns
    -------
    (N, 3) float64
        Unit normals pointing towards the camera (the image-orientation cross product),
        camera frame; (0, 0, -1) where the cross product vanishes.
    """
    intr = observation.intrinsics
    height, width = depth.shape
    u, v = pixels[:, 0].astype(np.intp), pixels[:, 1].astype(np.intp)

    def point(du: int, dv: int) -> NDArray[np.float64]:
        uu, vv = np.clip(u + du, 0, width - 1), np.clip(v + dv, 0, height - 1)
        return intr.deproject(np.stack([uu, vv], axis=-1).astype(float), depth[vv, uu])

    along_u = point(window, 0) - point(-window, 0)
    along_v = point(0, window) - point(0, -window)
    normal = -np.cross(along_u, along_v)
    norm = np.linalg.norm(normal, axis=-1, keepdims=True)
    normal = np.where(norm > 0, normal / np.where(norm > 0, norm, 1.0), [[0.0, 0.0, -1.0]])
    return normal


#: Plane-fit neighbourhood radius bounds, pixels (the cup radius projects to ~8 px at 0.65 m).
PLANE_FIT_PIXELS = (2, 16)
#: Fewest valid points for a plane fit; fewer drops the candidate.
PLANE_FIT_MIN_POINTS = 6


def plane_fit_normals(
    observation: Observation,
    pixels: NDArray,
    radius: float,
    region: NDArray[np.bool_],
    *,
    residuals: bool = False,
    depth_window: bool = True,
):
    """(N, 3) unit outward normals (towards the camera) by local plane fits, camera frame.

    For each pixel, the deprojected points of the raw depth image within ``radius`` meters
    of it in the image plane (``radius · f / depth`` pixels, one pixel radius for the batch
    from the median depth) that lie in ``region`` and within ``radius`` of its depth (a
    neighbour across a depth step is another surface) are fit by least squares; the normal
    is the eigenvector of the smallest eigenvalue of their covariance. Rows with fewer than
    :data:`PLANE_FIT_MIN_POINTS` such points are NaN.

    Parameters
    ----------
    observation : Observation
    pixels : (N, 2) int
        ``(u, v)``.
    radius : float
        Meters.
    region : (H, W) bool
        Pixels that may enter a fit (the object mask without missing pixels).
    residuals : bool
        Also return each fit's RMS point-to-plane distance, (N,) meters (NaN where the
        normal is).
    depth_window : bool
        Keep only points within ``radius`` of the center's depth (the normal of the surface
        under the center); False fits every region point of the disc (is the footprint flat?).

    Returns
    -------
    normals : (N, 3) float64
        Unit normals with negative camera z (towards the camera), camera frame; NaN rows
        where too few points were fit.
    rms : (N,) float64
        Only with ``residuals``: RMS point-to-plane distance, meters.
    """
    intr = observation.intrinsics
    depth = observation.depth
    height, width = depth.shape
    u, v = pixels[:, 0].astype(np.intp), pixels[:, 1].astype(np.intp)
    if len(u) == 0:
        return (np.zeros((0, 3)), np.zeros(0)) if residuals else np.zeros((0, 3))
    center_depth = depth[v, u].astype(np.float64)
    r_px = radius * intr.fx / _median(center_depth)
    r_px = int(np.clip(np.ceil(r_px), *PLANE_FIT_PIXELS))
    du, dv = np.meshgrid(np.arange(-r_px, r_px + 1), np.arange(-r_px, r_px + 1))
    disc = du**2 + dv**2 <= r_px**2
    du, dv = du[disc], dv[disc]
    uu, vv = u[:, None] + du[None], v[:, None] + dv[None]  # (N, K)
    inside = (uu >= 0) & (uu < width) & (vv >= 0) & (vv < height)
    uu, vv = np.clip(uu, 0, width - 1), np.clip(vv, 0, height - 1)
    z = depth[vv, uu].astype(np.float64)
    valid = inside & region[vv, uu]
    if depth_window:
        valid &= np.abs(z - center_depth[:, None]) <= radius
    points = intr.deproject(np.stack([uu, vv], axis=-1).astype(float), z)  # (N, K, 3)
    w = valid.astype(np.float64)
    count = w.sum(axis=1)
    mean = np.einsum("nk,nkd->nd", w, points) / np.maximum(count, 1.0)[:, None]
    offsets = points - mean[:, None]
    cov = np.einsum("nk,nki,nkj->nij", w, offsets, offsets)
    values, vectors = np.linalg.eigh(cov)
    normal = vectors[:, :, 0]
    normal *= np.where(normal[:, 2] > 0, -1.0, 1.0)[:, None]  # towards the camera (-z)
    normal[count < PLANE_FIT_MIN_POINTS] = np.nan
    if residuals:
        rms = np.sqrt(np.maximum(values[:, 0], 0.0) / np.maximum(count, 1.0))
        return normal, np.where(count < PLANE_FIT_MIN_POINTS, np.nan, rms)
    return normal


def _measured_object_pixels(observation: Observation) -> NDArray[np.bool_]:
    """(H, W) bool: object pixels the sensor measured (not inpainted); a new array."""
    region = observation.object_mask.copy()
    if observation.missing is not None:
        region &= ~observation.missing
    return region


def _disc(radius: int) -> NDArray[np.uint8]:
    span = np.arange(-radius, radius + 1)
    return (span[:, None] ** 2 + span[None, :] ** 2 <= radius**2).astype(np.uint8)


def suction_region(observation: Observation, config: SuctionSamplerConfig) -> NDArray[np.bool_]:
    """(H, W) bool: pixels where a cup's whole footprint lies on measured object surface.

    Measured object pixels (not missing before inpainting), the mask eroded by
    ``mask_erosion_px``, at least ``min_height`` above the support plane (when one is known),
    then eroded by the cup's footprint (``footprint_radius`` projected at the nearest object
    depth), at least ``min_dist_from_boundary`` from the image border. Computed once per
    observation and config (read-only).

    Parameters
    ----------
    observation : Observation
        Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
    config : SuctionSamplerConfig
        ``mask_erosion_px`` and ``min_dist_from_boundary`` (pixels), ``min_height`` and
        ``footprint_radius`` (meters; None skips the footprint erosion).

    Returns
    -------
    (H, W) bool
        Read-only; True where a cup may be centered, image pixels (row v, column u).
    """
    return observation.derived(
        ("suction_region", config), lambda: _suction_region(observation, config)
    )


def _suction_region(observation: Observation, config: SuctionSamplerConfig) -> NDArray[np.bool_]:
    import cv2

    height, width = observation.shape
    margin = config.min_dist_from_boundary
    region = _measured_object_pixels(observation)
    if config.mask_erosion_px:
        region = cv2.erode(region.astype(np.uint8), _disc(config.mask_erosion_px)) > 0
    plane = observation.support_plane
    if config.min_height > 0 and plane is not None and region.any():
        rows, cols = np.nonzero(region)
        points = observation.points[rows, cols]
        low = points @ plane[:3] + plane[3] < config.min_height
        region[rows[low], cols[low]] = False
    if config.footprint_radius is not None and region.any():
        nearest = float(observation.depth[region].min())
        radius = math.ceil(observation.intrinsics.fx * config.footprint_radius / nearest)
        region = cv2.erode(region.astype(np.uint8), _disc(radius)) > 0
    region[:margin], region[height - margin :] = False, False
    region[:, :margin], region[:, width - margin :] = False, False
    return region


def suction_at(
    observation: Observation, config: SuctionSamplerConfig, pixels: NDArray
) -> SuctionCandidates:
    """Suction candidates at integer (N, 2) pixels ``(u, v)`` whose approach is allowed.

    The approach is the inward surface normal (:func:`plane_fit_normals` or, with
    ``normal_method='cross'``, :func:`surface_normals`); a pixel is kept when the approach is
    within ``max_approach_angle`` of the optical axis and, for plane fits with
    ``max_plane_residual`` set, the footprint is that planar.

    Parameters
    ----------
    observation : Observation
        Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
    config : SuctionSamplerConfig
        ``normal_method``, ``normal_radius``, ``footprint_radius``, ``max_plane_residual``
        (meters), ``normal_window``, ``gaussian_sigma`` (pixels), ``max_approach_angle``
        (radians).
    pixels : (N, 2) int
        Candidate pixels (u, v), image pixels, inside the image.

    Returns
    -------
    SuctionCandidates
        The kept pixels in their order: centers (u, v), in-plane approach angles
        ``atan2(a_y, a_x)`` and angles to the optical axis (radians), contact depths
        (camera-frame z, meters).
    """
    pixels = np.asarray(pixels).reshape(-1, 2).astype(np.intp)
    residual = None
    if config.normal_method == "plane_fit":
        region = _measured_object_pixels(observation)
        normal = plane_fit_normals(observation, pixels, config.normal_radius, region)
        if config.max_plane_residual is not None:  # the whole footprint, steps included
            radius = config.footprint_radius or config.normal_radius
            _, residual = plane_fit_normals(
                observation, pixels, radius, region, residuals=True, depth_window=False
            )
    else:
        smooth = _smooth(observation.depth, config.gaussian_sigma)
        normal = surface_normals(observation, pixels, smooth, config.normal_window)
    approach = -normal
    with np.errstate(invalid="ignore"):
        approach_angle = np.arccos(np.clip(approach[:, 2], -1.0, 1.0))
        keep = approach_angle <= config.max_approach_angle  # NaN (too few points) is dropped
        if residual is not None and config.max_plane_residual is not None:
            keep &= residual <= config.max_plane_residual
    pixels, approach = pixels[keep], approach[keep]
    depths = observation.depth[pixels[:, 1], pixels[:, 0]].astype(np.float64)
    return SuctionCandidates(
        ImageSuctionGraspBatch(
            pixels.astype(np.float64),
            np.arctan2(approach[:, 1], approach[:, 0]),
            approach_angle[keep],
            depths,
        )
    )


def suction_candidates(
    observation: Observation,
    config: SuctionSamplerConfig,
    rng: np.random.Generator,
    *,
    num_grasps: int | None = None,
) -> SuctionCandidates:
    """Suction candidates on the object mask (see the module docstring).

    Pixels are drawn uniformly without replacement from :func:`suction_region` (twice the
    wanted count) and filtered by :func:`suction_at`.

    Parameters
    ----------
    observation : Observation
        Prepared depth image ((H, W) float32 meters, camera frame), intrinsics and mask.
    config : SuctionSamplerConfig
    rng : numpy.random.Generator
        Draws the pixels.
    num_grasps : int, optional
        Overrides ``config.num_grasps``.

    Returns
    -------
    SuctionCandidates
        Up to ``num_grasps`` (default ``config.num_grasps``), random order; may be empty.
    """
    wanted = config.num_grasps if num_grasps is None else num_grasps
    width = observation.shape[1]
    flat = np.flatnonzero(suction_region(observation, config))
    flat = rng.choice(flat, size=min(len(flat), 2 * wanted), replace=False)
    candidates = suction_at(observation, config, np.stack([flat % width, flat // width], -1))
    return candidates.subset(np.arange(min(wanted, len(candidates))))
