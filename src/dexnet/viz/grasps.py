"""Pictures of parallel-jaw grasps on objects, colored by a quality value."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from dexnet.viz.meshes import draw_mesh, plt

__all__ = ["save_grasp_figure"]


def save_grasp_figure(
    mesh,
    grasps: Sequence,
    path: str | Path,
    values: np.ndarray | None = None,
    label: str = "quality",
    title: str = "",
    contacts: np.ndarray | None = None,
) -> Path:
    """Save a PNG of the object with each grasp drawn (jaw line, or suction approach stem).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Object, object frame, meters.
    grasps : sequence of ParallelJawGrasp or SuctionGrasp
    path : str or Path
        Output PNG.
    values : (N,) float, optional
        Color of each grasp (viridis, with a colorbar labeled ``label``); default one color.
    contacts : (N, 2, 3) float, optional
        Contact points to draw as segment ends (NaN rows fall back to the open jaw ends).

    Returns
    -------
    Path
    """
    fig = plt.figure(figsize=(11, 5))
    views = ((22, -60), (70, 20))
    cmap = plt.get_cmap("viridis")
    vmax = float(np.nanmax(values)) if values is not None and len(values) else 1.0
    norm = plt.Normalize(0.0, vmax if vmax > 0 else 1.0)
    for i, (elev, azim) in enumerate(views):
        ax = fig.add_subplot(1, 2, i + 1, projection="3d")
        draw_mesh(ax, mesh, color=(0.75, 0.75, 0.78))
        ax.computed_zorder = False
        for j, grasp in enumerate(grasps):
            if hasattr(grasp, "endpoints"):  # parallel jaw: the closing line
                ends = np.array(grasp.endpoints)
            else:  # suction: a 1 cm stem ending at the target point
                ends = np.array([grasp.point - 0.01 * grasp.approach, grasp.point])
            if contacts is not None and np.isfinite(contacts[j]).all():
                ends = contacts[j]
            color = cmap(norm(values[j])) if values is not None else "tab:red"
            ax.plot(*ends.T, color=color, linewidth=1.6, zorder=3)
            ax.scatter(*ends.T, color=color, s=6, zorder=4)
        ax.view_init(elev=elev, azim=azim)
    if values is not None:
        mappable = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
        fig.colorbar(mappable, ax=fig.axes, shrink=0.7, label=label)
    fig.suptitle(title or f"{len(grasps)} grasps")
    path = Path(path)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
