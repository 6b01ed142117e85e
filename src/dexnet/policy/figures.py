"""Pictures of plans: the depth image with the top grasps drawn and labelled by q.

Kept apart from the policies (STYLE.md habit 6); matplotlib is imported on use, with the
Agg backend. :func:`depth_preview_png` is a fast colormapped PNG (no matplotlib figure)
for the web page of :mod:`dexnet.serve`.
"""

from __future__ import annotations

from os import PathLike

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dexnet.policy.action import GraspAction

__all__ = ["depth_colors", "depth_preview_png", "grasp_segments", "save_plan_figure"]


def grasp_segments(action: GraspAction, suction_tick: float = 12.0) -> NDArray[np.float64]:
    """(2, 2) pixel endpoints to draw: the open jaws, or a tick along a suction approach."""
    c = action.center_px
    if action.kind == "parallel_jaw":
        return action.grasp.endpoints[0]
    direction = np.array([np.cos(action.angle), np.sin(action.angle)])
    lean = np.sin(float(action.grasp.approach_angles[0]))
    return np.stack([c, c + suction_tick * max(lean, 0.2) * direction])


def depth_colors(depth: ArrayLike, mask: ArrayLike | None = None) -> NDArray[np.uint8]:
    """(H, W, 3) uint8 RGB image of a depth image (near = yellow), robust range.

    Missing pixels (0/NaN) are gray. With a ``mask`` the range runs from its nearest depth
    to the surface around it, and the colors outside it are dimmed.
    """
    import matplotlib

    image = np.asarray(depth, dtype=np.float64)
    valid = np.isfinite(image) & (image > 0)
    if not valid.any():
        return np.full((*image.shape, 3), 128, np.uint8)
    low, high = np.percentile(image[valid], [1.0, 99.0])
    if mask is not None and np.any(np.asarray(mask, dtype=bool) & valid):
        # contrast where the grasps are: from the mask's nearest depth to the surface
        # around it (its bounding box grown by half)
        inside = np.asarray(mask, dtype=bool) & valid
        rows, cols = np.nonzero(inside)
        grow_v, grow_u = (np.ptp(rows) + 1) // 2, (np.ptp(cols) + 1) // 2
        box = image[
            max(rows.min() - grow_v, 0) : rows.max() + grow_v + 1,
            max(cols.min() - grow_u, 0) : cols.max() + grow_u + 1,
        ]
        low = float(image[inside].min())
        high = max(float(np.percentile(box[np.isfinite(box) & (box > 0)], 95.0)), low + 0.01)
    scaled = np.clip((image - low) / max(high - low, 1e-6), 0.0, 1.0)
    lut = (matplotlib.colormaps["viridis_r"](np.linspace(0, 1, 256))[:, :3] * 255).astype(np.uint8)
    rgb = lut[np.where(valid, np.rint(scaled * 255), 0).astype(np.intp)]
    rgb[~valid] = 128
    if mask is not None:
        outside = ~np.asarray(mask, dtype=bool)
        rgb[outside] = (0.45 * rgb[outside] + 0.55 * 40).astype(np.uint8)
    return rgb


def depth_preview_png(depth: ArrayLike, mask: ArrayLike | None = None) -> bytes:
    """PNG bytes of :func:`depth_colors` (same size as the image)."""
    import cv2

    ok, data = cv2.imencode(".png", depth_colors(depth, mask)[..., ::-1])
    if not ok:  # pragma: no cover - cv2 always encodes uint8 RGB
        raise RuntimeError("PNG encoding failed")
    return data.tobytes()


def save_plan_figure(
    depth: ArrayLike,
    action: GraspAction,
    path: str | PathLike[str],
    mask: ArrayLike | None = None,
    title: str = "",
) -> None:
    """Write a PNG of the depth image with the top-k grasps of ``action``.

    Parameters
    ----------
    depth : (H, W) float
        Meters (the observation's depth).
    action : GraspAction
        Its ``top_k`` (or the action alone) is drawn; the best in red, labelled with q.
    path : path
        PNG to write.
    mask : (H, W) bool, optional
        Segmask; the outside is dimmed.
    title : str
        Figure title (default: policy, q and timing).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    rgb = depth_colors(depth, mask)
    height, width = rgb.shape[:2]
    figure, axes = plt.subplots(figsize=(8, 8 * height / width + 0.5), dpi=100)
    axes.imshow(rgb, interpolation="nearest")
    actions = list(action.top_k) or [action]
    for rank, item in reversed(list(enumerate(actions))):
        color = "red" if rank == 0 else "orange"
        (a, b) = grasp_segments(item)
        axes.plot([a[0], b[0]], [a[1], b[1]], color=color, linewidth=3 if rank == 0 else 1.5)
        axes.plot(*item.center_px, "o", color=color, markersize=5 if rank == 0 else 3)
        if item.q is not None:
            axes.annotate(
                f"{item.q:.2f}",
                item.center_px,
                xytext=(6, -6),
                textcoords="offset points",
                color="white",
                fontsize=8,
                bbox={"facecolor": color, "alpha": 0.7, "pad": 1, "lw": 0},
            )
    q = "n/a" if action.q is None else f"{action.q:.3f}"
    status = "  DECLINED" if action.declined else ""
    total = action.timing.get("total", 0.0) * 1000
    axes.set_title(title or f"{action.policy}: q = {q}{status}  ({total:.0f} ms)")
    axes.set_xlim(-0.5, width - 0.5)
    axes.set_ylim(height - 0.5, -0.5)
    axes.set_xlabel("u (px)")
    axes.set_ylabel("v (px)")
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)
