"""Depth-image figures: colormap, colorbar and image grasps (used by ``dexnet render``)."""

from __future__ import annotations

from os import PathLike

import numpy as np
from numpy.typing import ArrayLike

__all__ = ["save_depth_figure"]


def save_depth_figure(
    depth: ArrayLike,
    path: str | PathLike[str],
    grasps=None,
    suction=None,
    title: str = "",
) -> None:
    """Write a PNG of a depth image (meters, missing pixels gray) with optional grasps.

    Parameters
    ----------
    depth : (H, W) float
        Meters; 0/NaN = missing.
    path : path
        PNG to write.
    grasps : ImageGraspBatch, optional
        Drawn as jaw lines with a dot at the center.
    suction : ImageSuctionGraspBatch, optional
        Drawn as dots with a short tick along the approach's in-plane direction.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    image = np.asarray(depth, dtype=np.float64)
    shown = np.ma.masked_where(~(np.isfinite(image) & (image > 0)), image)
    height, width = image.shape
    figure, axes = plt.subplots(figsize=(8, 8 * height / width + 0.6), dpi=100)
    cmap = matplotlib.colormaps["viridis"].with_extremes(bad="0.6")
    artist = axes.imshow(shown, cmap=cmap, interpolation="nearest")
    figure.colorbar(artist, ax=axes, fraction=0.035, pad=0.02, label="depth (m)")
    if grasps is not None and len(grasps):
        for (p, q), c in zip(grasps.endpoints, grasps.centers, strict=True):
            axes.plot([p[0], q[0]], [p[1], q[1]], color="tab:red", linewidth=1.5)
            axes.plot(*c, "o", color="tab:red", markersize=3)
    if suction is not None and len(suction):
        tick = 10.0 * np.stack([np.cos(suction.angles), np.sin(suction.angles)], axis=-1)
        for c, d in zip(suction.centers, tick, strict=True):
            axes.plot([c[0], c[0] + d[0]], [c[1], c[1] + d[1]], color="tab:orange")
            axes.plot(*c, "o", color="tab:orange", markersize=3)
    axes.set_xlim(-0.5, width - 0.5)
    axes.set_ylim(height - 0.5, -0.5)
    axes.set_title(title)
    axes.set_xlabel("u (px)")
    axes.set_ylabel("v (px)")
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
