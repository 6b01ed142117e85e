"""Object segments of a depth image of a heap, and the features that re-identify them.

A failed grasp is remembered by the segment it was on [8.4.10]. A segment is a connected
region of the object mask without a depth discontinuity inside: the depth is smoothed
(Gaussian, ``smooth_px``), a pixel whose depth differs from a 4-neighbour's by more than
``jump_m`` is an edge, the connected components of the mask minus the edges are the
segments (``scipy.ndimage.label``), components under ``min_pixels`` are dropped, and every
other mask pixel joins the nearest segment. Objects touching at the same height stay one
segment; the memory then masks both, which costs candidates, never a wrong grasp.

Features (:class:`SegmentFeatures`): pixel centroid, area, mean depth and the square roots
of the pixel covariance's eigenvalues (the spread along the segment's principal axes, px).
The thesis embeds the segment's depth patch with a CNN; this geometric descriptor is our
stated choice (docs/deviations.md): it needs no training data and is invariant to the small
translations and rotations a failed grasp gives an object.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dexnet.policy.config import SegmentationConfig

__all__ = ["SegmentFeatures", "segment_at", "segment_depth", "segment_features"]


def segment_depth(
    depth: NDArray, mask: NDArray[np.bool_], config: SegmentationConfig | None = None
) -> NDArray[np.int32]:
    """Label the object segments of a depth image.

    Parameters
    ----------
    depth : (H, W) float
        Camera-frame depth, meters, no missing pixels.
    mask : (H, W) bool
        Object pixels (the bin's contents).
    config : SegmentationConfig, optional

    Returns
    -------
    (H, W) int32
        0 outside the mask (and where no segment is large enough), else 1..K.
    """
    from scipy import ndimage  # here: planning without a memory never pays its import

    config = config or SegmentationConfig()
    mask = np.asarray(mask, dtype=bool)
    d = np.asarray(depth, dtype=np.float64)
    if config.smooth_px > 0:
        d = ndimage.gaussian_filter(d, config.smooth_px, mode="nearest")
    edge = np.zeros(d.shape, dtype=bool)
    jump_v = np.abs(np.diff(d, axis=0)) > config.jump_m
    jump_h = np.abs(np.diff(d, axis=1)) > config.jump_m
    edge[:-1] |= jump_v
    edge[1:] |= jump_v
    edge[:, :-1] |= jump_h
    edge[:, 1:] |= jump_h
    labels, count = ndimage.label(mask & ~edge)
    if count == 0:
        return np.zeros(d.shape, dtype=np.int32)
    sizes = np.bincount(labels.ravel(), minlength=count + 1)
    keep = sizes >= config.min_pixels
    keep[0] = False
    relabel = np.zeros(count + 1, dtype=np.int32)
    relabel[keep] = np.arange(1, int(keep.sum()) + 1, dtype=np.int32)
    labels = relabel[labels]
    if not keep.any():
        return labels
    # every other mask pixel (edges, dropped specks) joins the nearest kept segment
    _, (rows, cols) = ndimage.distance_transform_edt(labels == 0, return_indices=True)
    grown = labels[rows, cols]
    return np.where(mask, grown, 0).astype(np.int32)


@dataclass(frozen=True)
class SegmentFeatures:
    """What re-identifies a segment in a later image.

    Attributes
    ----------
    centroid : (2,) float
        ``(u, v)`` pixel centroid.
    area : int
        Pixels.
    depth : float
        Mean camera depth, meters.
    spread : (2,) float
        Square roots of the pixel covariance's eigenvalues, largest first, pixels.
    """

    centroid: NDArray[np.float64]
    area: int
    depth: float
    spread: NDArray[np.float64]

    def matches(self, other: SegmentFeatures, config: SegmentationConfig) -> bool:
        """Whether ``other`` is plausibly the same object, moved at most a little.

        Parameters
        ----------
        other : SegmentFeatures
            A segment of a later image.
        config : SegmentationConfig
            ``max_shift_px`` (centroid shift, pixels), ``max_area_ratio`` (factor bounding the
            change of area and of each principal spread) and ``max_depth_change_m`` (mean
            depth change, meters).

        Returns
        -------
        bool
            True when every change is within its bound.
        """
        if np.linalg.norm(self.centroid - other.centroid) > config.max_shift_px:
            return False
        if abs(np.log(other.area / self.area)) > np.log(config.max_area_ratio):
            return False
        if abs(other.depth - self.depth) > config.max_depth_change_m:
            return False
        ratio = (other.spread + 1.0) / (self.spread + 1.0)
        return bool(np.all(np.abs(np.log(ratio)) <= np.log(config.max_area_ratio)))


def segment_features(labels: NDArray[np.int32], depth: NDArray) -> dict[int, SegmentFeatures]:
    """Features of every segment of ``labels`` (from :func:`segment_depth`), by label.

    Parameters
    ----------
    labels : (H, W) int32
        Segment labels, 0 outside every segment.
    depth : (H, W) float
        Camera-frame depth of the same image, meters.

    Returns
    -------
    dict of int to SegmentFeatures
        Per nonzero label: centroid (u, v) and spread in pixels, area in pixels, mean depth
        in meters; empty when no pixel is labelled.
    """
    out: dict[int, SegmentFeatures] = {}
    rows, cols = np.nonzero(labels)
    if rows.size == 0:
        return out
    ids = labels[rows, cols]
    order = np.argsort(ids, kind="stable")
    rows, cols, ids = rows[order], cols[order], ids[order]
    starts = np.flatnonzero(np.r_[True, ids[1:] != ids[:-1]])
    for start, stop in zip(starts, np.r_[starts[1:], ids.size], strict=True):
        u = cols[start:stop].astype(np.float64)
        v = rows[start:stop].astype(np.float64)
        points = np.stack([u, v], axis=1)
        centroid = points.mean(axis=0)
        spread = np.zeros(2)
        if len(points) > 1:
            eig = np.linalg.eigvalsh(np.cov(points, rowvar=False))
            spread = np.sqrt(np.clip(eig[::-1], 0.0, None))
        out[int(ids[start])] = SegmentFeatures(
            centroid, int(stop - start), float(depth[rows[start:stop], cols[start:stop]].mean()),
            spread,
        )  # fmt: skip
    return out


def segment_at(labels: NDArray[np.int32], center_px: NDArray, radius_px: float) -> int:
    """The segment under a pixel ``(u, v)``, else the most frequent one within ``radius_px``.

    Returns 0 when no segment lies that close.

    Parameters
    ----------
    labels : (H, W) int32
        Segment labels, 0 outside every segment.
    center_px : (2,) float
        Pixel (u, v), image pixels (rounded to the nearest pixel).
    radius_px : float
        Search radius around it, pixels.

    Returns
    -------
    int
        The segment label (on ties, the smallest of the most frequent), or 0.
    """
    height, width = labels.shape
    u, v = (round(float(c)) for c in np.asarray(center_px, dtype=np.float64)[:2])
    if 0 <= v < height and 0 <= u < width and labels[v, u] > 0:
        return int(labels[v, u])
    r = int(np.ceil(radius_px))
    v0, v1, u0, u1 = max(v - r, 0), min(v + r + 1, height), max(u - r, 0), min(u + r + 1, width)
    if v0 >= v1 or u0 >= u1:
        return 0
    window = labels[v0:v1, u0:u1]
    vv, uu = np.mgrid[v0:v1, u0:u1]
    near = (window > 0) & ((uu - u) ** 2 + (vv - v) ** 2 <= radius_px**2)
    if not near.any():
        return 0
    return int(np.bincount(window[near]).argmax())
