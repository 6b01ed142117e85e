"""A 2D GPIS from an overhead depth image of one object on a table (thesis A.0.2).

1. Frames (F, H, W) are averaged pixel by pixel over their valid values (finite, > 0), which
   divides the sensor's per-frame noise variance by the number of valid frames.
2. Two segmentations: the given ``mask`` (e.g. the colour segmentation) and the depth's own:
   the probability that a pixel stands more than ``min_height`` above the table plane (fitted
   around the mask, robustly), Φ((z_table − z − h) / σ_z), with σ_z from the sensor model
   of :mod:`dexnet.render.noise` (σ_z² = σ_ε² + Var(α) z², per averaged frame). Pixels
   with no valid depth count as object in the depth segmentation (A.0.2: missing
   measurements are caused by the object).
3. Occupancy: the two combined, each weighted by its inverse variance (the mask's a
   parameter, the depth segmentation's its Bernoulli variance p(1 − p) + 0.01).
4. The M × M grid covers the square around the mask with a margin; a cell's occupancy is
   the mean over its pixels (area resampling). SDF by Euclidean distance transforms of the
   thresholded occupancy (positive outside), truncated to ± ``truncation`` cells, in meters
   at the table's depth.
5. Observation noise per cell: the transform's quantization cell²/12 plus (2 cells)² times
   4 o (1 − o), which is 0 where the segmentations agree and the whole term where they split
   evenly. Cells whose pixels are mostly missing are left out of the training set; the
   GPIS's constant negative mean makes them lean to "object".

Grid frame: x along image columns, y along rows, meters in the table plane, origin at the
grid's cell (0, 0) center (:class:`~dexnet.gpis.grid.SdfGrid`).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy import ndimage
from scipy.special import ndtr

from dexnet.errors import DepthImageError
from dexnet.gpis.grid import SdfGrid
from dexnet.gpis.model import GPIS
from dexnet.render.config import NoiseConfig

__all__ = ["DepthGPIS", "gpis_from_depth"]


@dataclass(frozen=True)
class DepthGPIS:
    """A GPIS built from a depth image, its grid and the intermediate maps (M × M)."""

    gpis: GPIS
    grid: SdfGrid
    occupancy: np.ndarray
    sdf: np.ndarray
    noise: np.ndarray
    observed: np.ndarray
    table_depth: float
    window: tuple  # (row0, col0, side) in pixels


def _average(depth) -> tuple[np.ndarray, np.ndarray]:
    frames = np.asarray(depth, dtype=np.float64)
    if frames.ndim == 3 and frames.shape[-1] == 1:
        frames = frames[..., 0]
    if frames.ndim == 2:
        frames = frames[None]
    if frames.ndim != 3:
        raise DepthImageError(f"depth must be (H, W), (H, W, 1) or (F, H, W), got {frames.shape}")
    valid = np.isfinite(frames) & (frames > 0)
    count = valid.sum(axis=0)
    total = np.where(valid, frames, 0.0).sum(axis=0)
    return np.where(count > 0, total / np.maximum(count, 1), np.nan), count


def gpis_from_depth(
    depth,
    mask,
    intrinsics,
    grid_size: int = 40,
    margin: float = 0.15,
    min_height: float = 0.005,
    mask_variance: float = 0.05,
    noise: NoiseConfig | None = None,
    table_depth: float | None = None,
    truncation: float = 5.0,
    **gpis_options,
) -> DepthGPIS:
    """The A.0.2 construction (module docstring).

    Parameters
    ----------
    depth : (H, W), (H, W, 1) or (F, H, W) float
        Depth frames, m; NaN or ≤ 0 marks a missing pixel.
    mask : (H, W) bool or uint8
        The object's segmentation (nonzero: object).
    intrinsics : CameraIntrinsics
        The camera (only fx, fy are used: metric cell size at the table's depth).
    grid_size : int
        M.
    margin : float
        Extra side on each border of the grid, as a fraction of the object's larger side.
    min_height : float
        Height above the table that counts as object, m.
    mask_variance : float
        Variance of the given mask as an occupancy estimate.
    noise : NoiseConfig, optional
        The sensor model (default: the rendering defaults, σ_ε = 5 mm, Var(α) = 1e-3).
    truncation : float
        Signed distances are clipped to ± this many cells (a truncated SDF, as KinectFusion
        [122]): far from the surface the SDF is a smooth ramp whose likelihood would pick a
        bandwidth too long for thin parts.
    table_depth : float, optional
        A flat table at this depth, m; default: a plane fitted to the valid pixels around
        the mask (the table may be tilted to the camera).
    gpis_options
        Passed to :class:`~dexnet.gpis.model.GPIS` (``scale``, ``bandwidth``, ``seed``...).

    Raises
    ------
    DepthImageError
        Shapes disagree, the mask is empty, or no table is visible.
    """
    z, frames = _average(depth)
    m = np.asarray(mask)
    if m.ndim == 3 and m.shape[-1] == 1:
        m = m[..., 0]
    if m.shape != z.shape:
        raise DepthImageError(f"mask {m.shape} and depth {z.shape} differ in shape")
    m = m > 0
    if not m.any():
        raise DepthImageError("the object mask is empty: nothing to build a GPIS of")
    valid = np.isfinite(z)
    near = _near(m)
    if table_depth is None:
        table = _table_plane(z, valid & ~m & near)
    else:
        table = np.full(z.shape, float(table_depth))
    noise = noise or NoiseConfig()
    alpha_var = noise.gamma_shape * noise.gamma_scale**2 if noise.multiplicative else 0.0
    eps_var = noise.sigma**2 if noise.additive else 0.0
    zz = np.where(valid, z, table)
    sigma_z = np.sqrt((eps_var + alpha_var * zz**2) / np.maximum(frames, 1)) + 1e-6
    p_depth = np.where(valid, ndtr((table - zz - min_height) / sigma_z), 1.0)
    p_depth = np.where(near, p_depth, 0.0)  # other objects and walls stay out
    v_depth = p_depth * (1 - p_depth) + 0.01
    occupancy = (m / mask_variance + p_depth / v_depth) / (1 / mask_variance + 1 / v_depth)
    # the square window around the mask's bounding box, with the margin
    rows, cols = np.nonzero(m)
    r0, r1, c0, c1 = rows.min(), rows.max() + 1, cols.min(), cols.max() + 1
    side = max(int(np.ceil(max(r1 - r0, c1 - c0) * (1 + 2 * margin))), grid_size)
    rc, cc = (r0 + r1) // 2, (c0 + c1) // 2
    top, left = rc - side // 2, cc - side // 2
    window = _crop(occupancy, top, left, side, fill=0.0)
    missing = _crop((~valid).astype(np.float64), top, left, side, fill=0.0)
    # a cell's value: the mean over its pixels (area resampling)
    cells = cv2.resize(window, (grid_size, grid_size), interpolation=cv2.INTER_AREA)
    missing = cv2.resize(missing, (grid_size, grid_size), interpolation=cv2.INTER_AREA)
    table_depth = float(table[np.clip(rc, 0, z.shape[0] - 1), np.clip(cc, 0, z.shape[1] - 1)])
    cell = side / grid_size * table_depth / np.sqrt(intrinsics.fx * intrinsics.fy)
    occupied = cells >= 0.5
    if not occupied.any():
        raise DepthImageError("no grid cell is occupied: the object is smaller than a cell")
    sdf = ndimage.distance_transform_edt(~occupied) - ndimage.distance_transform_edt(occupied)
    sdf = np.clip(sdf, -truncation, truncation) * cell
    variance = cell**2 / 12 + (2 * cell) ** 2 * 4 * cells * (1 - cells)
    observed = missing < 0.5
    grid = SdfGrid(origin=np.array([0.5 * cell, 0.5 * cell]), cell=cell, size=grid_size)
    points = grid.points()[observed.ravel()]
    gpis = GPIS(
        points, sdf.ravel()[observed.ravel()], variance.ravel()[observed.ravel()], **gpis_options
    )
    return DepthGPIS(gpis, grid, cells, sdf, variance, observed, table_depth, (top, left, side))


def _table_plane(z: np.ndarray, support: np.ndarray) -> np.ndarray:
    """(H, W) depth of the table plane z = a u + b v + c, fitted to ``support`` pixels.

    Least squares, twice trimmed to the residuals within 2.5 median absolute deviations, so
    clutter and the object's shadow edges do not tilt it.
    """
    v, u = np.nonzero(support)
    if len(u) < 10:
        raise DepthImageError("too few valid table pixels around the object: give table_depth")
    A = np.stack([u, v, np.ones_like(u)], axis=1).astype(np.float64)
    b = z[v, u]
    keep = np.ones(len(b), dtype=bool)
    for _ in range(3):
        coef, *_ = np.linalg.lstsq(A[keep], b[keep], rcond=None)
        residual = np.abs(A @ coef - b)
        mad = np.median(residual[keep]) + 1e-6
        keep = residual <= 2.5 * 1.4826 * mad
    vv, uu = np.mgrid[0 : z.shape[0], 0 : z.shape[1]]
    return coef[0] * uu + coef[1] * vv + coef[2]


def _near(mask: np.ndarray) -> np.ndarray:
    """Pixels within the mask's bounding box grown by half its size (clutter stays out)."""
    rows, cols = np.nonzero(mask)
    r0, r1, c0, c1 = rows.min(), rows.max(), cols.min(), cols.max()
    grow_r, grow_c = (r1 - r0) // 2 + 1, (c1 - c0) // 2 + 1
    near = np.zeros_like(mask)
    near[max(r0 - grow_r, 0) : r1 + grow_r + 1, max(c0 - grow_c, 0) : c1 + grow_c + 1] = True
    return near


def _crop(image: np.ndarray, top: int, left: int, side: int, fill: float) -> np.ndarray:
    out = np.full((side, side), fill, dtype=np.float64)
    H, W = image.shape
    r0, c0 = max(top, 0), max(left, 0)
    r1, c1 = min(top + side, H), min(left + side, W)
    if r1 > r0 and c1 > c0:
        out[r0 - top : r1 - top, c0 - left : c1 - left] = image[r0:r1, c0:c1]
    return out
