"""Figures of energy-bounded cages: Fig. 6.5-style cage panels and Fig. 6.7-style diagrams."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np


def _fill(ax, polygon, **style) -> None:
    x, y = polygon.exterior.xy
    ax.fill(np.asarray(x) * 1000, np.asarray(y) * 1000, **style)


def draw_cage(ax, part, gripper, cage) -> None:
    """One panel: gripper (black), part at the cage pose (blue), the force on the part, û.

    The arrow is the nominal force on the part in the gripper frame (down the potential:
    gravity, or friction opposing a push), as the thesis's ``f``. Axes in millimeters.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        2D axis to draw on; its title is set to the energy and the potential.
    part : dexnet.caging.Part
        Polygon in meters, part frame; drawn at ``cage.pose`` and scaled to millimeters.
    gripper : dexnet.caging.Obstacles
        Jaw polygons, meters, gripper frame.
    cage : dexnet.caging.synthesis.Cage
        Its ``pose`` (x, y in meters, θ in radians, gripper frame), ``energy`` (meters times
        force; inf for a complete cage) and ``potential``.
    """
    for polygon in gripper.polygons:
        _fill(ax, polygon, color="black")
    _fill(ax, part.placed(cage.pose), color="tab:blue", alpha=0.85)
    x, y = cage.pose[0] * 1000, cage.pose[1] * 1000
    direction = -cage.potential.direction
    length = 0.8 * part.radius * 1000
    ax.annotate(
        "",
        xy=(x + direction[0] * length, y + direction[1] * length),
        xytext=(x, y),
        arrowprops={"arrowstyle": "->", "color": "tab:red", "lw": 1.5},
    )
    energy = "∞ (complete cage)" if math.isinf(cage.energy) else f"{cage.energy * 1000:.1f} mm"
    ax.set_title(
        f"û = {energy}\n{cage.potential.name} {math.degrees(cage.potential.angle):.0f}°", fontsize=8
    )
    ax.set_aspect("equal")
    ax.tick_params(labelsize=6)


def plot_cages(result, path: Path, *, count: int = 6, title: str | None = None) -> Path:
    """The ``count`` best cages of a :class:`~dexnet.caging.Synthesis`, one panel each.

    Parameters
    ----------
    result : dexnet.caging.Synthesis
        Its ``cages`` in their stored order (best first), ``part`` and ``grippers``.
    path : Path
        PNG to write.
    count : int
        Draw at most this many cages, three panels per row.
    title : str, optional
        Figure title; default names the part and the number of samples.

    Returns
    -------
    Path
        ``path``.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cages = result.cages[:count]
    columns = max(1, min(3, len(cages)))
    rows = max(1, math.ceil(len(cages) / columns))
    fig, axes = plt.subplots(rows, columns, figsize=(3.2 * columns, 3.2 * rows), squeeze=False)
    for ax in axes.ravel()[len(cages) :]:
        ax.axis("off")
    if not cages:
        axes[0, 0].text(0.5, 0.5, "no cage above the energy threshold", ha="center", va="center")
    for ax, cage in zip(axes.ravel(), cages, strict=False):
        draw_cage(ax, result.part, result.grippers[cage.gripper_index], cage)
    fig.suptitle(title or f"EBCS-2D: {result.part.name}, s = {result.samples:,} (mm)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Path(path)


def plot_persistence(
    pairs: np.ndarray, path: Path, *, threshold: float = 0.0, selected: Sequence = ()
) -> Path:
    """Second persistence diagram (Fig. 6.7) in potentials: birth vs death of free components.

    Parameters
    ----------
    pairs : (M, 2) float
        ``(birth, death)`` potentials; death ``inf`` (complete cages) drawn on the top line.
    threshold : float
        Pairs with less persistence are drawn as pruned (red).
    selected : sequence of (birth, death)
        Pairs behind the returned cages (blue stars).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pairs = np.asarray(pairs, dtype=np.float64).reshape(-1, 2)
    fig, ax = plt.subplots(figsize=(4.2, 4.0))
    finite = np.isfinite(pairs[:, 1])
    top = pairs[finite, 1].max() if finite.any() else (pairs[:, 0].max() if len(pairs) else 1.0)
    low = pairs[:, 0].min() if len(pairs) else 0.0
    span = max(top - low, 1e-9)
    death = np.where(finite, pairs[:, 1], top + 0.08 * span)
    kept = (pairs[:, 1] - pairs[:, 0]) >= threshold
    ax.scatter(
        pairs[~kept, 0] * 1000, death[~kept] * 1000, s=6, color="tab:red", label="pruned", alpha=0.6
    )
    ax.scatter(
        pairs[kept, 0] * 1000, death[kept] * 1000, s=10, color="tab:gray", label="candidates"
    )
    if len(selected):
        chosen = np.asarray(selected, dtype=np.float64).reshape(-1, 2)
        chosen_death = np.where(np.isfinite(chosen[:, 1]), chosen[:, 1], top + 0.08 * span)
        ax.scatter(
            chosen[:, 0] * 1000,
            chosen_death * 1000,
            marker="*",
            s=80,
            color="tab:blue",
            label="cages",
        )
    line = np.array([low, top + 0.1 * span]) * 1000
    ax.plot(line, line, color="black", lw=0.8)
    if (~finite).any():
        ax.axhline((top + 0.08 * span) * 1000, color="black", ls=":", lw=0.8)
    ax.set_xlabel("birth potential (mm x force)")
    ax.set_ylabel("death potential (mm x force; dotted: never)")
    ax.set_title(f"second persistence: {len(pairs)} voids", fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return Path(path)
