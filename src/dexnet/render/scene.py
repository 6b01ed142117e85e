"""Scenes: objects at poses on a table, optional bin walls, and their segmentation labels.

World/table frame: z up, table plane z = 0 (DESIGN.md section 3). An object in stable pose
``i`` at planar pose ``(x, y, θ)`` sits at
``T_world_obj = Trans(x, y, 0) · Rz(θ) · T_table_obj`` (:func:`place_on_table`).

Segmentation labels (uint16, one per pixel, see :func:`object_label`):

- :data:`LABEL_NONE` = 0: nothing hit (missing depth),
- :data:`LABEL_TABLE` = 1: the table plane,
- :data:`LABEL_BIN` = 2: the bin walls,
- ``LABEL_FIRST_OBJECT + i`` = 3 + i: ``scene.objects[i]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import SceneError
from dexnet.geometry import is_rigid_transform, make_transform, rotation_about_z
from dexnet.render.config import PlanarPoseConfig

__all__ = [
    "LABEL_BIN",
    "LABEL_FIRST_OBJECT",
    "LABEL_NONE",
    "LABEL_TABLE",
    "Scene",
    "SceneObject",
    "bin_walls",
    "object_label",
    "place_on_table",
    "planar_pose",
    "sample_planar_poses",
    "table_mesh",
]

LABEL_NONE = 0
LABEL_TABLE = 1
LABEL_BIN = 2
LABEL_FIRST_OBJECT = 3
_MAX_OBJECTS = np.iinfo(np.uint16).max - LABEL_FIRST_OBJECT


def object_label(index: int) -> int:
    """Segmentation label of ``scene.objects[index]``."""
    return LABEL_FIRST_OBJECT + int(index)


def _check_pose(T: ArrayLike, what: str) -> NDArray[np.float64]:
    matrix = np.asarray(T, dtype=np.float64)
    if matrix.shape != (4, 4) or not bool(is_rigid_transform(matrix)):
        raise SceneError(f"{what}: pose must be a finite (4, 4) rigid transform, got {matrix!r}")
    return matrix


def _check_mesh(mesh: trimesh.Trimesh, what: str) -> trimesh.Trimesh:
    if not isinstance(mesh, trimesh.Trimesh):
        raise SceneError(f"{what}: expected a trimesh.Trimesh, got {type(mesh).__name__}")
    if len(mesh.faces) == 0:
        raise SceneError(f"{what}: mesh has no faces; nothing to render")
    if not np.all(np.isfinite(mesh.vertices)):
        raise SceneError(f"{what}: mesh has non-finite vertices")
    return mesh


@dataclass(frozen=True, eq=False)
class SceneObject:
    """A mesh at a pose in the world.

    Attributes
    ----------
    mesh : trimesh.Trimesh
        Surface in its own frame, meters. Treat as read-only (renderers cache it).
    T_world_obj : (4, 4) float64
        Maps mesh-frame points into the world.
    name : str
        For messages and figures.
    """

    mesh: trimesh.Trimesh
    T_world_obj: NDArray[np.float64]
    name: str = ""

    def __post_init__(self) -> None:
        what = f"scene object {self.name!r}"
        _check_mesh(self.mesh, what)
        object.__setattr__(self, "T_world_obj", _check_pose(self.T_world_obj, what))


@dataclass(frozen=True, eq=False)
class Scene:
    """Objects on an optional table, with optional bin walls.

    Attributes
    ----------
    objects : tuple of SceneObject
        Object ``i`` gets segmentation label ``LABEL_FIRST_OBJECT + i``.
    table : bool
        Render the square table ``|x|, |y| <= table_half_extent`` at z = 0.
    table_half_extent : float
        Meters.
    bin : trimesh.Trimesh or None
        Bin geometry in the world frame (e.g. :func:`bin_walls`), label :data:`LABEL_BIN`.

    Raises
    ------
    SceneError
        If the scene has nothing to render, or an object is invalid.
    """

    objects: tuple[SceneObject, ...] = ()
    table: bool = True
    table_half_extent: float = 1.0
    bin: trimesh.Trimesh | None = None
    _table_mesh: trimesh.Trimesh | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        objects = tuple(self.objects)
        for i, item in enumerate(objects):
            if not isinstance(item, SceneObject):
                raise SceneError(f"scene object {i} must be a SceneObject, got {type(item)}")
        if len(objects) > _MAX_OBJECTS:
            raise SceneError(
                f"at most {_MAX_OBJECTS} objects fit uint16 labels, got {len(objects)}"
            )
        if self.bin is not None:
            _check_mesh(self.bin, "bin")
        if not objects and not self.table and self.bin is None:
            raise SceneError(
                "scene is empty (no objects, table=False, no bin): nothing to render; add an "
                "object or set table=True"
            )
        if not (np.isfinite(self.table_half_extent) and self.table_half_extent > 0):
            raise SceneError(f"table_half_extent must be > 0 m, got {self.table_half_extent}")
        object.__setattr__(self, "objects", objects)
        if self.table:
            object.__setattr__(self, "_table_mesh", table_mesh(self.table_half_extent))

    @classmethod
    def from_meshes(
        cls, items: Sequence[tuple[trimesh.Trimesh, ArrayLike]], table: bool = True, **kwargs
    ) -> Scene:
        """Scene from ``[(mesh, T_world_mesh), ...]`` (the DESIGN.md ``render`` call form).

        Parameters
        ----------
        items : sequence of (trimesh.Trimesh, (4, 4) float)
            Meshes in their own frames, meters, and their poses ``T_world_mesh`` (map mesh
            points into the world frame, z up, table z = 0). Item ``i`` becomes the object
            named ``"mesh i"``, label ``LABEL_FIRST_OBJECT + i``.
        table : bool
            Render the table plane z = 0.
        **kwargs
            Other :class:`Scene` fields (``table_half_extent``, ``bin``).

        Returns
        -------
        Scene

        Raises
        ------
        SceneError
            If a mesh has no faces or non-finite vertices, a pose is not a finite rigid
            (4, 4) transform, or the scene is empty.
        """
        objects = tuple(SceneObject(mesh, T, name=f"mesh {i}") for i, (mesh, T) in enumerate(items))
        return cls(objects=objects, table=table, **kwargs)

    def render_items(self) -> list[tuple[trimesh.Trimesh, NDArray[np.float64], int]]:
        """``(mesh, T_world_mesh, label)`` for everything a renderer must draw."""
        items = [(o.mesh, o.T_world_obj, object_label(i)) for i, o in enumerate(self.objects)]
        if self._table_mesh is not None:
            items.append((self._table_mesh, np.eye(4), LABEL_TABLE))
        if self.bin is not None:
            items.append((self.bin, np.eye(4), LABEL_BIN))
        return items


def table_mesh(half_extent: float = 1.0) -> trimesh.Trimesh:
    """Square table top at z = 0, ``|x|, |y| <= half_extent`` meters, two triangles."""
    h = float(half_extent)
    vertices = [[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]]
    return trimesh.Trimesh(vertices, [[0, 1, 2], [0, 2, 3]], process=False)


def bin_walls(
    inner_size: tuple[float, float] = (0.4, 0.3),
    height: float = 0.1,
    thickness: float = 0.01,
    center: tuple[float, float] = (0.0, 0.0),
) -> trimesh.Trimesh:
    """Four walls of an open bin standing on the table (the table is its floor).

    Parameters
    ----------
    inner_size : (2,) float
        Inside length along x and y, meters.
    height, thickness : float
        Wall height and thickness, meters.
    center : (2,) float
        Bin center on the table, meters.
    """
    lx, ly = inner_size
    t = thickness
    cx, cy = center
    walls = []
    for size, offset in [
        ((lx + 2 * t, t, height), (0.0, 0.5 * (ly + t))),
        ((lx + 2 * t, t, height), (0.0, -0.5 * (ly + t))),
        ((t, ly, height), (0.5 * (lx + t), 0.0)),
        ((t, ly, height), (-0.5 * (lx + t), 0.0)),
    ]:
        wall = trimesh.creation.box(size)
        wall.apply_translation([cx + offset[0], cy + offset[1], 0.5 * height])
        walls.append(wall)
    return trimesh.util.concatenate(walls)


def planar_pose(x: float, y: float, theta: float) -> NDArray[np.float64]:
    """(4, 4) float64 ``Trans(x, y, 0) · Rz(θ)``: meters and radians, table frame.

    Parameters
    ----------
    x, y : float
        Translation on the table plane, meters, table (world) frame.
    theta : float
        Rotation about the table's +z axis, radians.

    Returns
    -------
    (4, 4) float64
        Rigid transform of the planar pose, table frame.
    """
    return make_transform(rotation_about_z(float(theta)), [float(x), float(y), 0.0])


def place_on_table(
    mesh: trimesh.Trimesh,
    T_table_obj: ArrayLike,
    x: float = 0.0,
    y: float = 0.0,
    theta: float = 0.0,
    name: str = "",
) -> SceneObject:
    """An object resting in a stable pose at planar pose ``(x, y, θ)``.

    Parameters
    ----------
    mesh : trimesh.Trimesh
        Object mesh, object frame (e.g. ``GraspableObject.mesh``).
    T_table_obj : (4, 4) float
        ``StablePose.T_table_obj``: object on z = 0 with its COM above the origin.
    x, y, theta : float
        Planar pose, meters and radians, table frame.
    name : str
        Object name, for messages and figures.

    Returns
    -------
    SceneObject
        With ``T_world_obj = planar_pose(x, y, θ) @ T_table_obj``.
    """
    T = planar_pose(x, y, theta) @ _check_pose(T_table_obj, f"stable pose of {name!r}")
    return SceneObject(mesh, T, name=name)


def sample_planar_poses(
    rng: np.random.Generator, n: int, config: PlanarPoseConfig | None = None
) -> NDArray[np.float64]:
    """(n, 3) float64 planar poses ``(x, y, θ)``, uniform on the config ranges [5.3.5].

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of randomness.
    n : int
        Number of poses.
    config : PlanarPoseConfig, optional
        ``x_range``, ``y_range`` (meters) and ``theta_range`` (radians); thesis values by
        default.

    Returns
    -------
    (n, 3) float64
        Columns ``x, y`` (meters, table frame) and ``θ`` (radians about +z); pass a row to
        :func:`planar_pose` or :func:`place_on_table`.
    """
    config = config or PlanarPoseConfig()
    return np.stack(
        [
            rng.uniform(*config.x_range, size=n),
            rng.uniform(*config.y_range, size=n),
            rng.uniform(*config.theta_range, size=n),
        ],
        axis=-1,
    )
