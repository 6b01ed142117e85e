"""Centered flips of grasp-aligned thumbnails: the symmetries of a grasp's picture.

A thumbnail's grasp center is pixel ``m = size // 2`` (:mod:`dexnet.render.thumbnails`), so a
flip maps column ``u`` to ``2m - u`` (for even sizes plain ``[::-1]`` would move the center by
one pixel); the column with no mirror partner (``u = 0`` for even sizes) repeats the nearest
edge column. Columns run along the jaw axis (parallel jaw) or across the approach (suction).

The flip sets [4.2.3, 8.3.3]: ``all`` = identity, left-right, up-down and both (a half turn,
which swaps a parallel-jaw grasp's fingers: the same grasp); ``mirror`` = identity and
left-right (suction: an up-down flip would reverse the projected approach direction, which
runs along +v); ``none``. Training augments with one element per sample
(:mod:`dexnet.learn.augment`); scoring may average q over the whole set
(:class:`dexnet.policy.scoring.GQCNNQuality`). Torch-free.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dexnet.errors import UnknownNameError

__all__ = ["SYMMETRIES", "centered_flip_index", "flip_set_for", "flip_thumbnails"]

#: Symmetry sets: which of (flip columns, flip rows) each element applies.
SYMMETRIES = {
    "all": ((False, False), (True, False), (False, True), (True, True)),
    "mirror": ((False, False), (True, False)),
    "none": ((False, False),),
}


def centered_flip_index(size: int) -> NDArray[np.intp]:
    """(size,) source index of each pixel after a flip about the center pixel ``size // 2``."""
    m = size // 2
    return np.clip(2 * m - np.arange(size), 0, size - 1)


def flip_set_for(gripper: str, setting: str = "auto") -> str:
    """The flip set of ``setting`` ('auto': 'all' for parallel jaw, 'mirror' for suction).

    Parameters
    ----------
    gripper : {"parallel_jaw", "suction"}
    setting : {"auto", "all", "mirror", "none"}

    Returns
    -------
    str
        A key of :data:`SYMMETRIES`.

    Raises
    ------
    UnknownNameError
        ``setting`` is not 'auto' or a key of :data:`SYMMETRIES`.
    """
    if setting == "auto":
        return "all" if gripper == "parallel_jaw" else "mirror"
    if setting not in SYMMETRIES:
        raise UnknownNameError(
            f"unknown flip set {setting!r}; known: auto, {', '.join(SYMMETRIES)}"
        )
    return setting


def flip_thumbnails(images: NDArray, flip_u: bool, flip_v: bool) -> NDArray:
    """Thumbnails flipped about their center pixel.

    Parameters
    ----------
    images : (N, H, W) or (N, H, W, C) array
        Thumbnails, grasp center at ``(H // 2, W // 2)``.
    flip_u, flip_v : bool
        Flip the columns (u), the rows (v).

    Returns
    -------
    array of the input's shape (a view when neither flip applies)
    """
    out = images
    if flip_u:
        out = out[:, :, centered_flip_index(images.shape[2])]
    if flip_v:
        out = out[:, centered_flip_index(images.shape[1])]
    return out
