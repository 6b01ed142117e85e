"""Static pictures of meshes with matplotlib (headless): objects and their stable poses."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # headless; set before pyplot is imported anywhere
import matplotlib.pyplot as plt
import numpy as np
import trimesh
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

__all__ = ["draw_mesh", "save_object_views", "save_stable_pose_grid"]

_LIGHT = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
_BASE_COLOR = np.array([0.35, 0.55, 0.85])


def draw_mesh(
    ax,
    mesh: trimesh.Trimesh,
    T: np.ndarray | None = None,
    table: bool = False,
    color: Sequence[float] = _BASE_COLOR,
) -> None:
    """Draw ``mesh`` (optionally transformed by ``T``) on a 3D axis, Lambert-shaded.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        Target axis.
    mesh : trimesh.Trimesh
        Surface in meters.
    T : (4, 4) float, optional
        Transform applied to the vertices before drawing (e.g. ``T_table_obj``).
    table : bool
        Draw the plane z = 0 under the object.
    color : (3,) float
        RGB in [0, 1].
    """
    vertices = mesh.vertices if T is None else trimesh.transform_points(mesh.vertices, T)
    triangles = vertices[mesh.faces]
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)
    shade = 0.35 + 0.65 * np.clip(normals @ _LIGHT, 0.0, 1.0)
    colors = np.clip(shade[:, None] * np.asarray(color)[None, :], 0, 1)
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    center, radius = (lo + hi) / 2, max((hi - lo).max() / 2, 1e-6) * 1.1
    if table:
        r = radius * 1.3
        xs = center[0] + np.array([-r, r, r, -r])
        ys = center[1] + np.array([-r, -r, r, r])
        plane = Poly3DCollection([np.c_[xs, ys, np.zeros(4)]], facecolors=(0.8, 0.8, 0.75, 1.0))
        ax.computed_zorder = False  # the table is always behind the object resting on it
        plane.set_zorder(0)
        ax.add_collection3d(plane)
        center[2] = max(center[2], radius * 0.9)
    surface = Poly3DCollection(triangles, facecolors=colors, edgecolors="none")
    surface.set_zorder(1)
    ax.add_collection3d(surface)
    ax.set_xlim(center[0] - radius, center[0] + radius)
    ax.set_ylim(center[1] - radius, center[1] + radius)
    ax.set_zlim(center[2] - radius, center[2] + radius)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=22, azim=-60)
    ax.set_axis_off()


def save_stable_pose_grid(
    mesh: trimesh.Trimesh,
    transforms: Sequence[np.ndarray],
    probabilities: Sequence[float],
    path: str | Path,
    title: str = "",
    max_poses: int = 12,
) -> Path:
    """Save a PNG grid with the object resting in each stable pose and its probability.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Object in its object frame.
    transforms : sequence of (4, 4) float
        ``T_table_obj`` of each pose, likeliest first.
    probabilities : sequence of float
        Probability of each pose.
    path : str or Path
        Output PNG.
    title : str
        Figure title (e.g. the object key).
    max_poses : int
        Draw at most this many poses; the caption says how many were left out.

    Returns
    -------
    Path
        The written file.
    """
    count = min(len(transforms), max_poses)
    cols = min(max(count, 1), 4)
    rows = max(math.ceil(count / cols), 1)
    fig = plt.figure(figsize=(3.0 * cols, 3.0 * rows + 0.5))
    for i in range(count):
        ax = fig.add_subplot(rows, cols, i + 1, projection="3d")
        draw_mesh(ax, mesh, transforms[i], table=True)
        ax.set_title(f"pose {i}: p = {probabilities[i]:.3f}", fontsize=10)
    if count == 0:
        ax = fig.add_subplot(1, 1, 1, projection="3d")
        draw_mesh(ax, mesh)
        ax.set_title("no stable pose above the probability threshold", fontsize=10)
    hidden = len(transforms) - count
    suffix = f" ({hidden} more not shown)" if hidden > 0 else ""
    fig.suptitle(f"{title}: {len(transforms)} stable poses{suffix}", fontsize=11)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path


def save_object_views(mesh: trimesh.Trimesh, path: str | Path, title: str = "") -> Path:
    """Save a PNG with three views of the object in its object frame.

    The views are a perspective one, the top (x right, y up) and the front (x right, z up);
    the panel titles name the axes (the axes themselves are hidden).

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Object surface, meters, object frame (drawn untransformed).
    path : str or Path
        PNG to write.
    title : str
        Figure title (e.g. the object key).

    Returns
    -------
    Path
        The written file.
    """
    fig = plt.figure(figsize=(9, 3.4))
    for i, (elev, azim) in enumerate(((22, -60), (90, -90), (0, -90))):
        ax = fig.add_subplot(1, 3, i + 1, projection="3d")
        draw_mesh(ax, mesh)
        ax.view_init(elev=elev, azim=azim)
        ax.set_title(("perspective", "top (x right, y up)", "front (x right, z up)")[i])
    fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return path
