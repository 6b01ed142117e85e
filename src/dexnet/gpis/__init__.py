"""Gaussian process implicit surfaces (thesis appendix A): shape uncertainty from depth.

- :class:`GPIS`: GP regression on signed-distance observations in the plane (scikit-learn),
  posterior mean, variance, mean gradient, joint samples on a grid.
- :func:`gpis_from_depth`: the A.0.2 construction from an overhead depth image and a mask.
- :func:`force_closure_2d`, :func:`grasp_probability`, :class:`GPISGraspArms`: planar
  parallel-jaw grasps' force closure over shape samples, P_F, and bandit arms.
- :class:`SdfGrid`: the M × M grid the SDFs live on.
"""

from dexnet.gpis.construct import DepthGPIS, gpis_from_depth
from dexnet.gpis.grasps import (
    GPISGraspArms,
    PlanarGrasps,
    antipodal_planar_grasps,
    force_closure_2d,
    grasp_probability,
)
from dexnet.gpis.grid import SdfGrid
from dexnet.gpis.model import GPIS

__all__ = [
    "GPIS",
    "DepthGPIS",
    "GPISGraspArms",
    "PlanarGrasps",
    "SdfGrid",
    "antipodal_planar_grasps",
    "force_closure_2d",
    "gpis_from_depth",
    "grasp_probability",
]
