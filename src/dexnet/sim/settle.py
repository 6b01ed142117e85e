"""Settling: run a world until its objects are at rest.

Poses are compared over windows rather than speeds thresholded, because resting contacts
vibrate at a few mm/s with amplitudes of microns (random_urdfs heaps, measured: 0.01 mm and
0.01° per 0.5 s), which a speed test mistakes for motion.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from dexnet.sim.world import PhysicsWorld

__all__ = ["SettleResult", "pose_changes", "settle"]


@dataclass(frozen=True)
class SettleResult:
    """Outcome of :func:`settle`: at rest or not, and the simulated time it took."""

    settled: bool
    steps: int
    sim_time: float


def pose_changes(before: np.ndarray, after: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Translation and rotation between two sets of poses.

    Parameters
    ----------
    before, after : (n, 7) float
        Positions (meters) and unit quaternions (w, x, y, z).

    Returns
    -------
    moved : (n,) float64
        Meters.
    turned : (n,) float64
        Radians, ``2 acos |<q0, q1>|``.
    """
    moved = np.linalg.norm(after[:, :3] - before[:, :3], axis=1)
    dots = np.clip(np.abs(np.sum(after[:, 3:] * before[:, 3:], axis=1)), 0.0, 1.0)
    return moved, 2.0 * np.arccos(dots)


def settle(world: PhysicsWorld, max_time: float | None = None) -> SettleResult:
    """Step until no object moves more than ``SettleConfig`` allows within a window.

    Parameters
    ----------
    world : PhysicsWorld
    max_time : float, optional
        Bound on simulated seconds (default ``SettleConfig.max_time``).
    """
    cfg = world.config.settle
    window = max(1, round(cfg.window / world.timestep))
    windows = max(1, int(np.ceil((max_time or cfg.max_time) / cfg.window)))
    before = world.pose_array()
    for i in range(1, windows + 1):
        world.step(window)
        after = world.pose_array()
        moved, turned = pose_changes(before, after)
        if np.all(moved <= cfg.max_translation) and np.all(turned <= cfg.max_rotation):
            return SettleResult(True, i * window, i * window * world.timestep)
        before = after
    return SettleResult(False, windows * window, windows * window * world.timestep)
