"""Pictures of plans: the depth image with a colorbar (m) and the top grasps, labelled by q.

Kept apart from the policies (STYLE.md habit 6); matplotlib is imported on use, with the
Agg backend. :func:`depth_preview_png` is a fast colormapped PNG (no matplotlib figure)
for the web page of :mod:`dexnet.serve`.
"""

from __future__ import annotations

from os import PathLike
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:  # annotations only: viz draws, it never imports the planners
    from dexnet.policy.action import GraspAction

__all__ = [
    "add_depth_colorbar",
    "depth_colors",
    "depth_preview_png",
    "depth_range",
    "draw_grasps",
    "grasp_segments",
    "plan_figure",
    "save_depth_only",
    "save_plan_figure",
    "save_zoomed_plan",
]


def grasp_segments(action: GraspAction, suction_tick: float = 12.0) -> NDArray[np.float64]:
    """(2, 2) pixel endpoints to draw: the open jaws, or a tick along a suction approach.

    Parameters
    ----------
    action : GraspAction
        A planned grasp; only its first image grasp is used.
    suction_tick : float
        Suction only: tick length, pixels, for an approach perpendicular to the optical
        axis; the tick is ``suction_tick · max(sin(approach_angle), 0.2)`` pixels long, so a
        head-on approach still shows a short tick in its in-plane direction.

    Returns
    -------
    (2, 2) float64
        Rows are the two endpoints, image pixels ``(u, v)``: the open jaw tips (parallel
        jaw) or the contact point and the tick's end (suction).
    """
    c = action.center_px
    if action.kind == "parallel_jaw":
        return action.grasp.endpoints[0]
    direction = np.array([np.cos(action.angle), np.sin(action.angle)])
    lean = np.sin(float(action.grasp.approach_angles[0]))
    return np.stack([c, c + suction_tick * max(lean, 0.2) * direction])


#: Colormap of depth images: near is yellow, far is dark blue.
DEPTH_COLORMAP = "viridis_r"
#: Smallest depth range a colormap spans, meters: below it, sensor noise would fill the colors.
MIN_DEPTH_SPAN = 0.01
#: Colors of the chosen grasp and of the other top-k candidates in plan figures.
CHOSEN_COLOR, OTHER_COLOR = "red", "orange"


def depth_range(depth: ArrayLike, mask: ArrayLike | None = None) -> tuple[float, float]:
    """``(near, far)`` depths in meters that :func:`depth_colors` maps to its colormap's ends.

    The 1st to 99th percentile of the valid pixels (> 0, finite), or their full range when
    that is narrower than :data:`MIN_DEPTH_SPAN`; with a ``mask``, from its nearest depth to
    the 95th percentile of the surface around it (its bounding box grown by half). Always at
    least :data:`MIN_DEPTH_SPAN` wide; ``(nan, nan)`` when no pixel is valid.

    Parameters
    ----------
    depth : (H, W) float
        Camera-frame z, meters; 0, negative or non-finite = missing.
    mask : (H, W) bool, optional
        Pixels of the object(s) to show with most contrast.

    Returns
    -------
    (float, float)
        ``(near, far)`` depths, meters.
    """
    image = np.asarray(depth, dtype=np.float64)
    valid = np.isfinite(image) & (image > 0)
    if not valid.any():
        return float("nan"), float("nan")
    low, high = np.percentile(image[valid], [1.0, 99.0])
    if high - low < MIN_DEPTH_SPAN:  # a small object on a big table: the table fills 1-99 %
        low, high = float(image[valid].min()), float(image[valid].max())
    if mask is not None and np.any(np.asarray(mask, dtype=bool) & valid):
        # contrast where the grasps are: from the mask's nearest depth to the surface around it
        inside = np.asarray(mask, dtype=bool) & valid
        rows, cols = np.nonzero(inside)
        grow_v, grow_u = (np.ptp(rows) + 1) // 2, (np.ptp(cols) + 1) // 2
        box = image[
            max(rows.min() - grow_v, 0) : rows.max() + grow_v + 1,
            max(cols.min() - grow_u, 0) : cols.max() + grow_u + 1,
        ]
        low = float(image[inside].min())
        high = float(np.percentile(box[np.isfinite(box) & (box > 0)], 95.0))
    return float(low), float(max(high, low + MIN_DEPTH_SPAN))


def depth_colors(depth: ArrayLike, mask: ArrayLike | None = None) -> NDArray[np.uint8]:
    """(H, W, 3) uint8 RGB image of a depth image (near = yellow) over :func:`depth_range`.

    Missing pixels (0/NaN) are gray. With a ``mask`` the colors outside it are dimmed.

    Parameters
    ----------
    depth : (H, W) float
        Camera-frame z, meters; 0, negative or non-finite = missing.
    mask : (H, W) bool, optional
        Sets the color range (see :func:`depth_range`); pixels outside it are dimmed.

    Returns
    -------
    (H, W, 3) uint8
        RGB, rows ``v`` by columns ``u`` as the depth image; all gray (128) when no pixel
        is valid.
    """
    import matplotlib

    image = np.asarray(depth, dtype=np.float64)
    valid = np.isfinite(image) & (image > 0)
    if not valid.any():
        return np.full((*image.shape, 3), 128, np.uint8)
    low, high = depth_range(image, mask)
    scaled = np.clip((image - low) / (high - low), 0.0, 1.0)
    colormap = matplotlib.colormaps[DEPTH_COLORMAP]
    lut = (colormap(np.linspace(0, 1, 256))[:, :3] * 255).astype(np.uint8)
    rgb = lut[np.where(valid, np.rint(scaled * 255), 0).astype(np.intp)]
    rgb[~valid] = 128
    if mask is not None:
        outside = ~np.asarray(mask, dtype=bool)
        rgb[outside] = (0.45 * rgb[outside] + 0.55 * 40).astype(np.uint8)
    return rgb


def add_depth_colorbar(figure, axes, depth: ArrayLike, mask: ArrayLike | None = None):
    """A colorbar in meters beside ``axes`` for an image drawn with :func:`depth_colors`.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        The figure holding ``axes``.
    axes : matplotlib.axes.Axes
        Showing ``depth_colors(depth, mask)``; the colorbar takes space from it.
    depth : (H, W) float
        The same depth image, meters.
    mask : (H, W) bool, optional
        The same mask; the label then says that the outside is dimmed.

    Returns
    -------
    matplotlib.colorbar.Colorbar or None
        None when no pixel is valid (nothing is added).
    """
    import matplotlib

    low, high = depth_range(depth, mask)
    if not np.isfinite(low):
        return None
    mappable = matplotlib.cm.ScalarMappable(
        norm=matplotlib.colors.Normalize(low, high), cmap=DEPTH_COLORMAP
    )
    colorbar = figure.colorbar(mappable, ax=axes, fraction=0.046, pad=0.02)
    colorbar.ax.yaxis.get_major_formatter().set_useOffset(False)
    colorbar.set_label("depth (m)" + (", dimmed outside the mask" if mask is not None else ""))
    return colorbar


def draw_grasps(axes, action: GraspAction, labels: bool = True) -> None:
    """Draw the top-k grasps of ``action`` (the chosen one in red) and a legend saying so.

    Parameters
    ----------
    axes : matplotlib.axes.Axes
        Showing the image in pixel coordinates.
    action : GraspAction
        Its ``top_k`` (or the action alone) is drawn; the first is the chosen grasp.
    labels : bool
        Annotate each grasp with its q.
    """
    from matplotlib.lines import Line2D

    actions = list(action.top_k) or [action]
    for rank, item in reversed(list(enumerate(actions))):
        color = CHOSEN_COLOR if rank == 0 else OTHER_COLOR
        (a, b) = grasp_segments(item)
        axes.plot([a[0], b[0]], [a[1], b[1]], color=color, linewidth=3 if rank == 0 else 1.5)
        axes.plot(*item.center_px, "o", color=color, markersize=5 if rank == 0 else 3)
        if labels and item.q is not None:
            axes.annotate(
                f"{item.q:.2f}",
                item.center_px,
                xytext=(6, -6),
                textcoords="offset points",
                color="white",
                fontsize=8,
                bbox={"facecolor": color, "alpha": 0.7, "pad": 1, "lw": 0},
            )
    shape = "jaws" if action.kind == "parallel_jaw" else "suction point, tick = approach"
    chosen = "declined: best candidate" if action.declined else "chosen grasp"
    handles = [
        Line2D([], [], color=CHOSEN_COLOR, linewidth=3, marker="o", label=f"{chosen} ({shape})")
    ]
    if len(actions) > 1:
        label = f"other top-{len(actions)} candidates"
        other = Line2D([], [], color=OTHER_COLOR, linewidth=1.5, marker="o", markersize=3)
        other.set_label(label)
        handles.append(other)
    axes.legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.8)


def depth_preview_png(depth: ArrayLike, mask: ArrayLike | None = None) -> bytes:
    """PNG bytes of :func:`depth_colors` (same size as the image).

    Parameters
    ----------
    depth : (H, W) float
        Camera-frame z, meters; 0, negative or non-finite = missing (gray).
    mask : (H, W) bool, optional
        Sets the color range; pixels outside it are dimmed.

    Returns
    -------
    bytes
        An 8-bit RGB PNG of W × H pixels.
    """
    import cv2

    ok, data = cv2.imencode(".png", depth_colors(depth, mask)[..., ::-1])
    if not ok:  # pragma: no cover - cv2 always encodes uint8 RGB
        raise RuntimeError("PNG encoding failed")
    return data.tobytes()


def plan_figure(
    depth: ArrayLike, action: GraspAction, mask: ArrayLike | None = None, title: str = ""
):
    """A matplotlib figure of the depth image, a depth colorbar (m) and the top-k grasps.

    Parameters as :func:`save_plan_figure`. The caller closes the figure
    (``matplotlib.pyplot.close``).
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    rgb = depth_colors(depth, mask)
    height, width = rgb.shape[:2]
    figure, axes = plt.subplots(figsize=(9, 8 * height / width + 0.5), dpi=100)
    axes.imshow(rgb, interpolation="nearest")
    add_depth_colorbar(figure, axes, depth, mask)
    draw_grasps(axes, action)
    q = "n/a" if action.q is None else f"{action.q:.3f}"
    status = "  DECLINED" if action.declined else ""
    total = action.timing.get("total", 0.0) * 1000
    axes.set_title(title or f"{action.policy}: q = {q}{status}  ({total:.0f} ms)")
    axes.set_xlim(-0.5, width - 0.5)
    axes.set_ylim(height - 0.5, -0.5)
    axes.set_xlabel("u (px)")
    axes.set_ylabel("v (px)")
    figure.tight_layout()
    return figure


def save_plan_figure(
    depth: ArrayLike,
    action: GraspAction,
    path: str | PathLike[str],
    mask: ArrayLike | None = None,
    title: str = "",
) -> None:
    """Write a PNG of the depth image, a depth colorbar (m) and the top-k grasps of ``action``.

    Parameters
    ----------
    depth : (H, W) float
        Meters (the observation's depth).
    action : GraspAction
        Its ``top_k`` (or the action alone) is drawn; the chosen grasp in red, the others in
        orange, each labelled with q; a legend says which is which.
    path : path
        PNG to write.
    mask : (H, W) bool, optional
        Segmask; the outside is dimmed.
    title : str
        Figure title (default: policy, q and timing).
    """
    import matplotlib.pyplot as plt

    figure = plan_figure(depth, action, mask, title)
    figure.savefig(path)
    plt.close(figure)


#: Pixels kept around the object's mask in :func:`save_zoomed_plan`.
ZOOM_MARGIN_PX = 48


def save_zoomed_plan(observation, action, path: Path, title: str) -> None:
    """A PNG of the depth image around the object, the top grasps drawn (best in red).

    :func:`save_plan_figure` shows the whole 640 × 480 image, where a
    tabletop object is a few dozen pixels wide; this crops to the mask plus a margin.

    Parameters
    ----------
    observation : dexnet.policy.Observation
        Its ``depth`` (H, W) float32 meters and ``segmask`` (H, W) bool or None (no mask,
        or an empty one, shows the whole image); the crop keeps :data:`ZOOM_MARGIN_PX`
        pixels around the mask.
    action : GraspAction
        Its ``top_k`` (or the action alone) is drawn, the chosen grasp in red, the others
        in orange; axes in image pixels ``(u, v)``.
    path : Path
        PNG to write.
    title : str
        Figure title.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    rgb = depth_colors(observation.depth, observation.segmask)
    height, width = rgb.shape[:2]
    mask = observation.segmask
    rows, cols = np.nonzero(mask) if mask is not None else (np.zeros(0), np.zeros(0))
    if len(rows) == 0:
        rows, cols = np.array([0, height - 1]), np.array([0, width - 1])
    v0, v1 = max(rows.min() - ZOOM_MARGIN_PX, 0), min(rows.max() + ZOOM_MARGIN_PX, height - 1)
    u0, u1 = max(cols.min() - ZOOM_MARGIN_PX, 0), min(cols.max() + ZOOM_MARGIN_PX, width - 1)
    figure, axes = plt.subplots(figsize=(4.5, 4.5 * (v1 - v0 + 1) / (u1 - u0 + 1) + 0.4))
    axes.imshow(rgb[v0 : v1 + 1, u0 : u1 + 1], interpolation="nearest",
                extent=(u0 - 0.5, u1 + 0.5, v1 + 0.5, v0 - 0.5))  # fmt: skip
    items = list(action.top_k) or [action]
    for rank, item in reversed(list(enumerate(items))):
        color = "red" if rank == 0 else "orange"
        (a, b) = grasp_segments(item)
        axes.plot([a[0], b[0]], [a[1], b[1]], color=color, linewidth=3 if rank == 0 else 1.5)
        axes.plot(*item.center_px, "o", color=color, markersize=5 if rank == 0 else 3)
    axes.set_xlim(u0 - 0.5, u1 + 0.5)
    axes.set_ylim(v1 + 0.5, v0 - 0.5)
    axes.set_title(title, fontsize=9)
    axes.set_xlabel("u (px)")
    axes.set_ylabel("v (px)")
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def save_depth_only(depth: ArrayLike, mask: ArrayLike | None, path: Path, title: str) -> None:
    """A PNG of the colormapped depth image with no grasp (a declined plan, for replays).

    Parameters
    ----------
    depth : (H, W) float
        Depth image, meters.
    mask : (H, W) bool, optional
        Object pixels (the colormap spans their depths).
    path : Path
        PNG to write.
    title : str
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    figure, axes = plt.subplots(figsize=(9, 7))
    axes.imshow(depth_colors(depth, mask))
    axes.set_title(title)
    figure.savefig(path)
    plt.close(figure)
