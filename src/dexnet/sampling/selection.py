"""Distances between parallel-jaw grasps and greedy selection of separated grasps.

The grasp distance is the original Dex-Net one (``ParallelJawPtGrasp3D.distance``):

    d(g, h) = ‖c_g − c_h‖ + α · (2/π) · arccos |a_g · a_h|

with centers c (meters), unit axes a (the absolute value makes the axis sign irrelevant) and
the axis weight α in meters (0.05 in the original): two grasps with the same center and
perpendicular axes are α apart.

Selection keeps grasps pairwise at least a minimum distance apart, proposing candidates either
farthest first (farthest-point sampling: the best spread, but it favours the extremes of the
candidate set, e.g. chords far from a sphere's center, axes at the friction cone's edge) or in
their given, random, order (the original's pruning: the kept grasps follow the candidate
distribution, i.e. uniform over antipodal pairs as in thesis 4.1).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from dexnet.errors import ConfigError

__all__ = ["GraspSelector", "SelectionOrder", "grasp_distances"]

SelectionOrder = Literal["farthest_point", "random_order"]


def grasp_distances(
    centers: np.ndarray, axes: np.ndarray, center: np.ndarray, axis: np.ndarray, axis_weight: float
) -> np.ndarray:
    """Distance from one grasp to many.

    Parameters
    ----------
    centers : (K, 3) float
        Grasp centers, meters.
    axes : (K, 3) float
        Unit grasp axes.
    center : (3,) float
        Center of the reference grasp, meters.
    axis : (3,) float
        Unit axis of the reference grasp.
    axis_weight : float
        Meters per unit of normalized axis angle (0 at parallel, 1 at perpendicular axes).

    Returns
    -------
    (K,) float64
        Grasp distances, meters.
    """
    center_distance = np.linalg.norm(centers - center, axis=1)
    cosine = np.clip(np.abs(axes @ axis), 0.0, 1.0)
    return center_distance + axis_weight * (2.0 / np.pi) * np.arccos(cosine)


class GraspSelector:
    """Greedy, lazy selection of grasps with a minimum separation.

    Each step proposes a candidate at least ``min_distance`` (in :func:`grasp_distances`) from
    every accepted grasp: with ``order="farthest_point"`` the farthest one, with
    ``"random_order"`` the first in the given order (pass candidates in random order). The
    caller accepts it (it then repels later proposals) or rejects it (it is dropped and repels
    nothing). Proposals stop when every remaining candidate is too close to an accepted grasp,
    so accepted grasps are pairwise at least ``min_distance`` apart and the set is maximal.
    With farthest-point order the first proposal is a uniformly random candidate and later
    ties go to the lowest index.

    Parameters
    ----------
    centers : (K, 3) float
        Candidate centers, meters.
    axes : (K, 3) float
        Candidate unit axes.
    min_distance : float
        Smallest allowed distance between accepted grasps, meters.
    axis_weight : float
        Axis term weight of the distance, meters.
    rng : numpy.random.Generator
        Picks the first farthest-point proposal.
    order : {"farthest_point", "random_order"}
        How proposals are ordered (see the module docstring for the trade-off).

    Raises
    ------
    ConfigError
        If ``order`` is not one of the two names.
    """

    def __init__(
        self,
        centers: np.ndarray,
        axes: np.ndarray,
        min_distance: float,
        axis_weight: float,
        rng: np.random.Generator,
        order: SelectionOrder = "farthest_point",
    ):
        if order not in ("farthest_point", "random_order"):
            raise ConfigError(f"order must be 'farthest_point' or 'random_order', got {order!r}")
        self._centers = np.asarray(centers, dtype=np.float64).reshape(-1, 3)
        self._axes = np.asarray(axes, dtype=np.float64).reshape(-1, 3)
        self._min_distance = float(min_distance)
        self._axis_weight = float(axis_weight)
        k = len(self._centers)
        # distance to the nearest accepted grasp; -inf marks proposed (accepted or rejected)
        self._nearest = np.full(k, np.inf)
        self._farthest = order == "farthest_point"
        self._first = int(rng.integers(k)) if (k and self._farthest) else -1
        self._pending: int | None = None
        self.accepted: list[int] = []

    def propose(self) -> int | None:
        """Index of the next candidate, or None when no candidate is far enough."""
        if self._pending is not None:
            raise RuntimeError("accept() or reject() the previous proposal first")
        if self._first >= 0:
            index, self._first = self._first, -1
        else:
            if len(self._nearest) == 0:
                return None
            eligible = self._nearest >= self._min_distance
            index = int(np.argmax(self._nearest if self._farthest else eligible))
            if not self._nearest[index] >= self._min_distance:
                return None
        self._nearest[index] = -np.inf
        self._pending = index
        return index

    def peek(self, count: int) -> list[int]:
        """The next ``count`` proposals if each of them were rejected, in proposal order.

        Rejections leave the distances unchanged, so this is the order :meth:`propose` follows
        until the next :meth:`accept`; callers can test a batch of upcoming candidates at once.
        """
        if self._pending is not None:
            raise RuntimeError("accept() or reject() the previous proposal first")
        head = [self._first] if self._first >= 0 else []
        nearest = self._nearest.copy()
        if head:
            nearest[head[0]] = -np.inf
        eligible = nearest >= self._min_distance
        if self._farthest:
            ranked = np.argsort(-nearest, kind="stable")[: max(count - len(head), 0)]
        else:
            ranked = np.flatnonzero(eligible)[:count]
        rest = [int(i) for i in ranked if eligible[i]]
        return (head + rest)[:count]

    def accept(self) -> None:
        """Keep the last proposal; it now repels the candidates near it."""
        index = self._take()
        d = grasp_distances(self._centers, self._axes, self._centers[index], self._axes[index],
                            self._axis_weight)  # fmt: skip
        np.minimum(self._nearest, d, out=self._nearest)
        self.accepted.append(index)

    def reject(self) -> None:
        """Drop the last proposal."""
        self._take()

    def _take(self) -> int:
        if self._pending is None:
            raise RuntimeError("nothing proposed")
        index, self._pending = self._pending, None
        return index

    def select(self, count: int) -> list[int]:
        """Accept proposals until ``count`` are accepted or none is left; the accepted indices."""
        while len(self.accepted) < count:
            if self.propose() is None:
                break
            self.accept()
        return list(self.accepted)
