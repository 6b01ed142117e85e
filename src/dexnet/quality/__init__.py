"""Grasp quality: force closure, Ferrari-Canny epsilon, wrench resistance, robust versions.

Array-level functions (:func:`ferrari_canny`, :func:`force_closure`,
:func:`wrench_resistance`) take contact points and normals; :func:`evaluate` and
:func:`robust` close a gripper's jaws on an object first. ``import dexnet.quality`` never
imports torch or a renderer.
"""

from __future__ import annotations

from dexnet.quality.ferrari_canny import epsilon_from_wrenches, ferrari_canny, force_closure
from dexnet.quality.metrics import METRICS, ClosedGrasps, close_grasps, evaluate, get_metric
from dexnet.quality.robust import RobustResult, robust
from dexnet.quality.suction import (
    SealResult,
    SuctionResistance,
    planarity_centroid,
    robust_suction,
    suction_seal,
    suction_wrench_resistance,
)
from dexnet.quality.wrench_resistance import (
    ResistanceResult,
    gravity_wrench,
    resist_wrench,
    wrench_resistance,
)

__all__ = [
    "METRICS",
    "ClosedGrasps",
    "ResistanceResult",
    "RobustResult",
    "SealResult",
    "SuctionResistance",
    "close_grasps",
    "epsilon_from_wrenches",
    "evaluate",
    "ferrari_canny",
    "force_closure",
    "get_metric",
    "gravity_wrench",
    "planarity_centroid",
    "resist_wrench",
    "robust",
    "robust_suction",
    "suction_seal",
    "suction_wrench_resistance",
    "wrench_resistance",
]
