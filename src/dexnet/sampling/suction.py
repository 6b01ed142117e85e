"""Suction grasp candidates on meshes: uniform surface points, approach along the inward normal.

Thesis 7.7.3: "a uniform distribution over points sampled on the object surface, with the
approach direction defined by the inward-facing surface normal at each point". Optionally the
approach is perturbed by a rotation exp(ω), ω ~ N(0, σ² I); near-duplicates are dropped and
grasps whose housing would hit the object (or the table, given a resting pose) are rejected.
"""

from __future__ import annotations

import logging

import numpy as np
from pydantic import Field

from dexnet.config import DexnetModel
from dexnet.geometry import so3_exp
from dexnet.grasps import SuctionGrasp
from dexnet.sampling.surface import sample_surface

__all__ = ["SuctionSamplerConfig", "suction_grasps"]

log = logging.getLogger(__name__)


class SuctionSamplerConfig(DexnetModel):
    """Settings of :func:`suction_grasps`."""

    candidates_per_grasp: int = Field(4, ge=1, description="Surface samples drawn per grasp.")
    approach_sigma: float = Field(
        0.0, ge=0, description="σ (rad) of the approach perturbation; 0: inward normal [7.7.3]."
    )
    min_distance: float = Field(0.0025, ge=0, description="Dedupe: min point distance, m.")
    check_collisions: bool = Field(True, description="Reject housing collisions.")


def suction_grasps(
    obj,
    cup,
    n: int = 100,
    *,
    rng: np.random.Generator,
    config: SuctionSamplerConfig | None = None,
    T_table_obj: np.ndarray | None = None,
) -> list[SuctionGrasp]:
    """Sample up to ``n`` suction grasps on ``obj``.

    Parameters
    ----------
    obj : GraspableObject
    cup : SuctionGripper
    n : int
        Grasps wanted.
    rng : numpy.random.Generator
    config : SuctionSamplerConfig, optional
    T_table_obj : (4, 4) float, optional
        Resting pose; when given, grasps whose housing goes below the table are rejected.

    Returns
    -------
    list of SuctionGrasp
        Object frame; fewer than ``n`` (with a logged warning) if the object cannot give them.
    """
    from dexnet.quality.suction import seal_grasps

    config = config or SuctionSamplerConfig()
    m = n * config.candidates_per_grasp
    points, normals, _ = sample_surface(obj.mesh, m, rng)
    approaches = -normals
    if config.approach_sigma > 0:
        rotations = so3_exp(config.approach_sigma * rng.standard_normal((m, 3)))
        approaches = np.einsum("mij,mj->mi", rotations, approaches)
    keep = _dedupe(points, config.min_distance)
    points, approaches = points[keep], approaches[keep]
    if config.check_collisions and len(points):
        from dexnet.grippers.suction_collision import SuctionCollisionChecker

        apex = seal_grasps(obj, cup, points, approaches).apex
        checker = SuctionCollisionChecker(cup, obj.mesh)
        free = ~checker.collides(apex, approaches)
        if T_table_obj is not None:
            free &= ~checker.table_collides(apex, approaches, T_table_obj)
        points, approaches = points[free], approaches[free]
    if len(points) < n:
        log.warning("%s: only %d of %d suction grasps found", obj.key, len(points), n)
    return [SuctionGrasp(p, v) for p, v in zip(points[:n], approaches[:n], strict=True)]


def _dedupe(points: np.ndarray, min_distance: float) -> np.ndarray:
    """Indices of points kept greedily in order so no two are closer than ``min_distance``."""
    if min_distance <= 0 or len(points) == 0:
        return np.arange(len(points))
    from scipy.spatial import cKDTree

    tree = cKDTree(points)
    taken = np.zeros(len(points), dtype=bool)
    blocked = np.zeros(len(points), dtype=bool)
    for i in range(len(points)):
        if blocked[i]:
            continue
        taken[i] = True
        blocked[tree.query_ball_point(points[i], min_distance)] = True
    return np.flatnonzero(taken)
