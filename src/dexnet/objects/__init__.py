"""Objects: load, repair and normalize meshes; mass properties; stable poses; sources.

>>> obj = dexnet.objects.load("builtin/box-00")        # or a path to any mesh file
>>> poses = dexnet.objects.stable_poses(obj)            # [StablePose(.T_table_obj, .probability)]
"""

from __future__ import annotations

from dexnet.objects.graspable import GraspableObject, make_object
from dexnet.objects.loading import mesh_from_arrays, read_mesh
from dexnet.objects.mass import MassProperties, mass_properties
from dexnet.objects.normalize import check_units, principal_axes, rescale_factor
from dexnet.objects.repair import RepairReport, repair_mesh
from dexnet.objects.sources import ObjectSource, get_source, list_keys, load, source_names
from dexnet.objects.stable_poses import StablePose, compute_stable_poses, stable_poses

__all__ = [
    "GraspableObject",
    "MassProperties",
    "ObjectSource",
    "RepairReport",
    "StablePose",
    "check_units",
    "compute_stable_poses",
    "get_source",
    "list_keys",
    "load",
    "make_object",
    "mass_properties",
    "mesh_from_arrays",
    "principal_axes",
    "read_mesh",
    "repair_mesh",
    "rescale_factor",
    "source_names",
    "stable_poses",
]
