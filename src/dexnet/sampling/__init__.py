"""Grasp candidates on meshes: antipodal parallel-jaw pairs, suction points, surface samples.

>>> grasps = dexnet.sampling.antipodal_grasps(obj, gripper, n=100, rng=rng)
"""

from __future__ import annotations

from dexnet.sampling.antipodal import (
    AntipodalCandidates,
    AntipodalSamplerConfig,
    antipodal_candidates,
    antipodal_grasps,
    sample_friction_cone,
)
from dexnet.sampling.selection import GraspSelector, SelectionOrder, grasp_distances
from dexnet.sampling.suction import SuctionSamplerConfig, suction_grasps
from dexnet.sampling.surface import sample_surface

__all__ = [
    "AntipodalCandidates",
    "AntipodalSamplerConfig",
    "GraspSelector",
    "SelectionOrder",
    "SuctionSamplerConfig",
    "antipodal_candidates",
    "antipodal_grasps",
    "grasp_distances",
    "sample_friction_cone",
    "sample_surface",
    "suction_grasps",
]
