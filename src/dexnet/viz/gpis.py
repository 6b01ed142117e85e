"""Figures of a depth-built GPIS.

The image, mean SDF with its zero contour, variance, samples, and planar grasps by P_F.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["plot_gpis"]


def plot_gpis(built, path, grasps=None, probability=None, samples=None, depth=None, title=""):
    """Write a 2 × 3 panel figure of a :class:`~dexnet.gpis.construct.DepthGPIS` to ``path``.

    Parameters
    ----------
    built : DepthGPIS
    path : str or Path
    grasps : PlanarGrasps, optional
        Drawn as jaw lines on the mean panel, coloured by ``probability`` (G,).
    samples : (S, M²) float, optional
        Up to 8 have their zero contours drawn.
    depth : (H, W) float, optional
        The source image, shown with the grid's window.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    g = built.grid
    M = g.size
    extent_mm = np.array([0, M * g.cell, M * g.cell, 0]) * 1000  # x right, y down as the image
    points = g.points()
    mean = built.gpis.mean(points).reshape(M, M)
    variance = built.gpis.variance(points).reshape(M, M)
    coords = (np.arange(M) + 0.5) * g.cell * 1000
    fig, axes = plt.subplots(2, 3, figsize=(13, 8.5))
    ax = axes[0, 0]
    if depth is not None:
        ax.imshow(depth, cmap="viridis")
        top, left, side = built.window
        ax.add_patch(Rectangle((left, top), side, side, fill=False, color="w", lw=1.5))
        ax.set_title("depth image and the GPIS window")
    else:
        ax.axis("off")
    ax = axes[0, 1]
    ax.imshow(built.occupancy, extent=extent_mm, cmap="gray_r", vmin=0, vmax=1)
    ax.set_title("occupancy (segmentations combined)")
    ax = axes[0, 2]
    limit = np.abs(built.sdf).max() * 1000
    im = ax.imshow(built.sdf * 1000, extent=extent_mm, cmap="RdBu", vmin=-limit, vmax=limit)
    ax.contour(coords, coords, built.sdf, levels=[0], colors="k")
    ax.set_title("observed SDF (mm); grey: unobserved")
    ax.imshow(
        np.where(built.observed, np.nan, 1.0),
        extent=extent_mm,
        cmap="Greys",
        alpha=0.6,
        vmin=0,
        vmax=1,
    )
    fig.colorbar(im, ax=ax, fraction=0.046)
    ax = axes[1, 0]
    im = ax.imshow(mean * 1000, extent=extent_mm, cmap="RdBu", vmin=-limit, vmax=limit)
    ax.contour(coords, coords, mean, levels=[0], colors="k", linewidths=2)
    if grasps is not None:
        colors = plt.cm.RdYlGn(
            np.asarray(probability if probability is not None else np.ones(len(grasps)))
        )
        a, b = grasps.endpoints()
        for p0, p1, c in zip(a * 1000, b * 1000, colors, strict=True):
            ax.plot([p0[0], p1[0]], [p0[1], p1[1]], color=c, lw=1.5)
            ax.plot([p0[0], p1[0]], [p0[1], p1[1]], "o", color=c, ms=2.5)
    ax.set_xlim(extent_mm[0], extent_mm[1])
    ax.set_ylim(extent_mm[2], extent_mm[3])
    ax.set_title("posterior mean SDF, zero contour; grasps by P_F")
    fig.colorbar(im, ax=ax, fraction=0.046)
    ax = axes[1, 1]
    im = ax.imshow(np.sqrt(variance) * 1000, extent=extent_mm, cmap="magma")
    ax.contour(coords, coords, mean, levels=[0], colors="c", linewidths=1)
    ax.set_title("posterior standard deviation (mm)")
    fig.colorbar(im, ax=ax, fraction=0.046)
    ax = axes[1, 2]
    ax.contour(coords, coords, mean, levels=[0], colors="k", linewidths=2.5)
    if samples is not None:
        for s in np.asarray(samples)[:8]:
            ax.contour(
                coords,
                coords,
                s.reshape(M, M),
                levels=[0],
                colors="tab:orange",
                linewidths=0.8,
                alpha=0.8,
            )
    ax.set_xlim(extent_mm[0], extent_mm[1])
    ax.set_ylim(extent_mm[2], extent_mm[3])
    ax.set_aspect("equal")
    ax.set_title("shape samples' zero contours (black: mean)")
    for a in axes.ravel()[1:]:
        a.set_xlabel("x (mm)")
        a.set_ylabel("y (mm)")
    fig.suptitle(title or "Gaussian process implicit surface (thesis appendix A)")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
