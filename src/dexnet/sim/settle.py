"""Settling: when a world's objects are at rest (``PhysicsWorld.settle`` steps until they are).

Poses are compared over windows rather than speeds thresholded, because resting contacts
vibrate at a few mm/s with amplitudes of microns (random_urdfs heaps, measured: 0.01 mm and
0.01° per 0.5 s), which a speed test mistakes for motion.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dexnet.sim.config import SettleConfig

__all__ = ["SettleResult", "at_rest", "pose_changes"]


@dataclass(frozen=True)
class SettleResult:
    """Outcome of ``PhysicsWorld.settle``: at rest or not, and the simulated time it took."""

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


def at_rest(before: np.ndarray, after: np.ndarray, config: SettleConfig) -> bool:
    """Whether no object moved or turned more than ``config`` allows between two snapshots.

    Parameters
    ----------
    before, after : (n, 7) float
        Poses a settling window apart, as ``PhysicsWorld.pose_array``.
    config : SettleConfig
        ``max_translation`` (meters) and ``max_rotation`` (radians) per window.
    """
    moved, turned = pose_changes(before, after)
    return bool(np.all(moved <= config.max_translation) and np.all(turned <= config.max_rotation))
