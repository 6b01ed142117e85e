"""The graspable object: a repaired, normalized mesh with its mass properties.

:func:`make_object` is the one place a raw mesh becomes a :class:`GraspableObject`; the
sources (built-ins, pybullet_data, folders, single files) all go through it.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
import trimesh

from dexnet.config import ObjectConfig
from dexnet.errors import InvalidMeshError
from dexnet.objects.mass import MassProperties, mass_properties
from dexnet.objects.normalize import check_units, principal_axes, rescale_factor
from dexnet.objects.repair import RepairReport, repair_mesh

__all__ = ["GraspableObject", "make_object"]

log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class GraspableObject:
    """A rigid object ready for grasp analysis, in the object frame.

    With the default ``frame="pca"`` the object frame has its axes along the principal axes
    and its origin at the center of mass, so ``center_of_mass`` is (0, 0, 0).

    Attributes
    ----------
    key : str
        Stable identifier, e.g. ``"builtin/box-03"`` or ``"pybullet/random_urdfs/042"``.
    mesh : trimesh.Trimesh
        Surface in meters, object frame. Treat as read-only.
    mass_properties : MassProperties
        Mass (kg), volume (m³), center of mass (m) and inertia (kg·m²), object frame.
    T_obj_file : (4, 4) float64
        Rigid transform taking scaled file coordinates into the object frame:
        ``p_obj = T_obj_file @ (scale * p_file)``.
    scale : float
        Total factor applied to the file's coordinates (units and rescale rule).
    repair : RepairReport
        What repair changed and what remains wrong.
    source : str
        Where the mesh came from (path or generator description).
    """

    key: str
    mesh: trimesh.Trimesh
    mass_properties: MassProperties
    T_obj_file: np.ndarray
    scale: float
    repair: RepairReport
    source: str = ""
    metadata: dict = field(default_factory=dict)

    @property
    def center_of_mass(self) -> np.ndarray:
        """(3,) float64, meters, object frame."""
        return self.mass_properties.center_of_mass

    @property
    def mass(self) -> float:
        """Kilograms."""
        return self.mass_properties.mass

    @property
    def extents(self) -> np.ndarray:
        """(3,) float64, axis-aligned bounding-box size in meters, object frame."""
        return np.asarray(self.mesh.extents, dtype=np.float64)

    @property
    def watertight(self) -> bool:
        """Whether the surface is closed (mass properties are exact)."""
        return self.repair.watertight

    def __repr__(self) -> str:
        ext = ", ".join(f"{e:.3f}" for e in self.extents)
        return (
            f"GraspableObject({self.key!r}, {len(self.mesh.faces)} faces, extents=({ext}) m, "
            f"mass={self.mass:g} kg, watertight={self.watertight})"
        )


def make_object(
    mesh: trimesh.Trimesh,
    key: str,
    config: ObjectConfig | None = None,
    source: str = "",
    metadata: dict | None = None,
) -> GraspableObject:
    """Repair, check units, normalize and measure a mesh.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Raw mesh in the file's units; not modified.
    key : str
        Identifier for the object, used in messages.
    config : ObjectConfig, optional
        Units scale, repair, frame, center-of-mass rule, rescale rule and mass.
    source : str
        Provenance recorded on the object.
    metadata : dict, optional
        Extra facts from the source (e.g. a URDF's mass), recorded on the object.

    Returns
    -------
    GraspableObject

    Raises
    ------
    UnitsError
        The size is implausible in meters and ``config.scale`` was not given.
    InvalidMeshError
        Degenerate or, with ``allow_open=False``, open meshes.
    """
    config = config or ObjectConfig()
    name = source or key
    units = config.scale if config.scale is not None else 1.0
    work = trimesh.Trimesh(vertices=mesh.vertices * units, faces=mesh.faces, process=False)
    check_units(work, name)
    if config.repair:
        work, report = repair_mesh(work, name)
    else:
        report = RepairReport(
            watertight=bool(work.is_watertight),
            winding_consistent=bool(work.is_winding_consistent),
        )
    if not report.watertight and not config.allow_open:
        raise InvalidMeshError(f"{name}: {report.summary()} (allow_open is False)")
    if report.issues:
        log.info("%s: %s", name, report.summary())

    T_obj_file = np.eye(4)
    rescale = 1.0
    if config.frame == "pca":
        rotation = principal_axes(work, config.pca_weighting)
        work.apply_transform(_rotation_transform(rotation))
        com = mass_properties(work, config.mass, config.center_of_mass, name).center_of_mass
        work.apply_translation(-com)
        rescale = rescale_factor(work, config.rescale, config.rescale_to)
        if config.rescale_only_shrinks:
            rescale = min(rescale, 1.0)
        if rescale != 1.0:
            work.apply_scale(rescale)
            check_units(work, f"{name} (after rescale x{rescale:.4g})")
        T_obj_file[:3, :3] = rotation
        T_obj_file[:3, 3] = -rescale * com
    properties = mass_properties(work, config.mass, config.center_of_mass, name)
    if config.density is not None:
        mass = min(config.density * properties.volume, config.mass)
        properties = mass_properties(work, mass, config.center_of_mass, name)
    return GraspableObject(
        key=key,
        mesh=work,
        mass_properties=properties,
        T_obj_file=T_obj_file,
        scale=units * rescale,
        repair=report,
        source=source,
        metadata=dict(metadata or {}),
    )


def _rotation_transform(rotation: np.ndarray) -> np.ndarray:
    """(4, 4) homogeneous transform of a (3, 3) rotation."""
    T = np.eye(4)
    T[:3, :3] = rotation
    return T
