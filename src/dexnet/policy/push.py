"""Plan a linear push that moves one segment into free space (thesis 8.4.10, ref. [29]).

The "free space" push of [29]: of ``directions`` directions in the table plane, take the one
whose swept corridor (the segment's width plus a margin, from behind the segment to
``length_m`` past it) holds the fewest points standing above the push height, points within
``descent_radius_m`` of the descent counting ten times, ties broken by pushing away from the
heap's centroid. Bin
walls are points above the push height too, so pushes into a wall lose. The push height is
``height_fraction`` of the segment's height above the floor around it, at least
``min_height_m``. Needs the camera pose (heights are world z).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dexnet.errors import CameraError
from dexnet.policy.config import PushConfig
from dexnet.policy.observation import Observation

__all__ = ["PushAction", "plan_push"]

#: Pixels subsampled by this stride in each direction for the obstruction counts.
_STRIDE = 2
#: The floor around a segment is this percentile of the world z of the non-segment points
#: within :data:`_FLOOR_RADIUS` of its centroid (the visible bin floor, not the walls).
_FLOOR_PERCENTILE = 10.0
_FLOOR_RADIUS = 0.12


@dataclass(frozen=True)
class PushAction:
    """A planned push, world frame (z up, table z = 0), meters.

    Attributes
    ----------
    start, end : (3,) float
        Where the closed fingertips start and stop, at the push height.
    target : int
        Segment label pushed.
    obstruction : int
        Points in the corridor (descent points ×10) of the chosen direction.
    planning_time : float
        Seconds.
    """

    start: NDArray[np.float64]
    end: NDArray[np.float64]
    target: int
    obstruction: int
    planning_time: float = 0.0

    def to_dict(self) -> dict:
        """JSON form."""
        return {"start": self.start.round(5).tolist(), "end": self.end.round(5).tolist(),
                "target": self.target, "obstruction": self.obstruction}  # fmt: skip


def plan_push(
    observation: Observation,
    labels: NDArray[np.int32],
    target: int,
    config: PushConfig | None = None,
) -> PushAction | None:
    """The push of segment ``target`` of ``labels`` (from :mod:`dexnet.policy.segments`).

    Returns None when the segment has no pixel.

    Parameters
    ----------
    observation : Observation
        Depth image (float32 meters, camera frame) with ``T_world_camera`` (required):
        its points are moved into the world frame (z up, table z = 0).
    labels : (H, W) int32
        Segment labels of the observation (0: not an object).
    target : int
        Label of the segment to push.
    config : PushConfig, optional
        Directions, push length, clearance, corridor margin and descent radius (meters),
        push height rule.

    Returns
    -------
    PushAction or None
        Start and end of the closed fingertips, world frame, meters, at the push height.

    Raises
    ------
    CameraError
        The observation has no camera pose.
    """
    start_time = time.perf_counter()
    config = config or PushConfig()
    if observation.T_world_camera is None:
        raise CameraError("planning a push needs the camera pose (T_world_camera)")
    T = observation.T_world_camera
    points = observation.points @ T[:3, :3].T + T[:3, 3]  # (H, W, 3) world
    mine = labels == target
    if not mine.any():
        return None
    own = points[mine]
    center = own[:, :2].mean(axis=0)
    sub = points[::_STRIDE, ::_STRIDE].reshape(-1, 3)
    others = sub[~mine[::_STRIDE, ::_STRIDE].reshape(-1)]
    near = np.linalg.norm(others[:, :2] - center, axis=1) < _FLOOR_RADIUS
    floor = float(np.percentile(others[near, 2], _FLOOR_PERCENTILE)) if near.any() else 0.0
    top = float(own[:, 2].max())
    height = max(floor + config.min_height_m, floor + config.height_fraction * (top - floor))
    high = others[others[:, 2] > height]
    heap = points[labels > 0][:, :2].mean(axis=0)
    away = center - heap
    best = None
    for k in range(config.directions):
        angle = 2 * np.pi * k / config.directions
        d = np.array([np.cos(angle), np.sin(angle)])
        n = np.array([-d[1], d[0]])
        along, across = (own[:, :2] - center) @ d, (own[:, :2] - center) @ n
        back = float(-along.min()) + config.clearance_m
        front = float(along.max()) + config.length_m
        half = float(np.abs(across).max()) + config.corridor_margin_m
        s, t = (high[:, :2] - center) @ d, (high[:, :2] - center) @ n
        corridor = int(np.count_nonzero((s > -back) & (s < front) & (np.abs(t) < half)))
        start_xy = center - back * d
        descent = int(np.count_nonzero(
            np.linalg.norm(high[:, :2] - start_xy, axis=1) < config.descent_radius_m
        ))  # fmt: skip
        score = (corridor + 10 * descent, -float(d @ away))
        if best is None or score < best[0]:
            best = (score, start_xy, start_xy + (back + front) * d)
    (obstruction, _), start_xy, end_xy = best
    return PushAction(
        np.array([*start_xy, height]), np.array([*end_xy, height]), int(target), obstruction,
        time.perf_counter() - start_time,
    )  # fmt: skip
