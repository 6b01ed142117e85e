"""Objects shipped in the ``pybullet`` wheel's ``pybullet_data`` folder.

The 1000 ``random_urdfs`` objects (keys ``pybullet/random_urdfs/000`` … ``999``) and the
named household models (duck, teddy, lego, mug, bunny, torus, soccer ball, jenga block,
domino, and the toy cylinder, prism, cube and shape sorter). Each URDF's visual mesh is read
with the URDF's ``<mesh scale>`` and ``<origin>`` applied, so the meshes are in meters; the
models without a URDF (bunny, torus, toys) are read as they are (their units vary: the
object rescale rule of the generation and benchmark configs sizes them for the gripper).
"""

from __future__ import annotations

import functools
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import trimesh

from dexnet.errors import DexnetError, MeshLoadError
from dexnet.objects.loading import read_mesh
from dexnet.objects.sources.base import ObjectSource, RawObject

__all__ = ["PybulletDataSource", "pybullet_data_path"]

#: Named pybullet_data models beside random_urdfs: key name → URDF (or mesh) path in
#: pybullet_data. All of them are household test objects (dexnet.objects.splits).
NAMED_URDFS = {
    "duck": "duck_vhacd.urdf",
    "teddy": "teddy_vhacd.urdf",
    "lego": "lego/lego.urdf",
    "mug": "objects/mug.urdf",
    "bunny": "bunny.obj",
    "torus": "torus/torus_textured.obj",
    "soccerball": "soccerball.urdf",
    "jenga": "jenga/jenga.urdf",
    "domino": "domino/domino.urdf",
    "toy-cylinder": "toys/cylinder.obj",
    "toy-prism": "toys/prism.obj",
    "toy-cube": "toys/cube.obj",
    "shape-sorter": "toys/shape_sorter.obj",
}


def pybullet_data_path() -> Path:
    """Folder of the installed ``pybullet_data`` package.

    Raises
    ------
    DexnetError
        pybullet is not installed.
    """
    try:
        import pybullet_data
    except ImportError as exc:  # pragma: no cover - pybullet is a required dependency
        raise DexnetError("pybullet is not installed: pip install pybullet==3.2.7") from exc
    return Path(pybullet_data.getDataPath())


class PybulletDataSource(ObjectSource):
    """Object source over ``pybullet_data`` URDFs (meters, URDF scale applied)."""

    name = "pybullet"

    def __init__(self, root: Path | None = None):
        self.root = Path(root) if root is not None else pybullet_data_path()

    @functools.cached_property
    def _urdfs(self) -> dict[str, Path]:
        """Key → URDF path, for every object present on disk."""
        found: dict[str, Path] = {}
        random_dir = self.root / "random_urdfs"
        for urdf in sorted(random_dir.glob("*/*.urdf")):
            found[f"{self.name}/random_urdfs/{urdf.stem}"] = urdf
        for key_name, rel in NAMED_URDFS.items():
            if (self.root / rel).is_file():
                found[f"{self.name}/{key_name}"] = self.root / rel
        return found

    def keys(self) -> list[str]:
        """All keys, random_urdfs first in numeric order, then the named models."""
        return list(self._urdfs)

    def __contains__(self, key: str) -> bool:
        return key in self._urdfs

    def read(self, key: str) -> RawObject:
        """Read one URDF's visual mesh in meters (or a named mesh as it is)."""
        self._check_key(key)
        urdf = self._urdfs[key]
        if urdf.suffix != ".urdf":  # a named mesh without a URDF
            mesh = read_mesh(urdf)
            return RawObject(key=key, mesh=mesh, origin=str(urdf), metadata={})
        mesh_path, scale, T_link_mesh, mass = parse_urdf_visual(urdf)
        mesh = read_mesh(mesh_path)
        mesh = trimesh.Trimesh(vertices=mesh.vertices * scale, faces=mesh.faces, process=False)
        mesh.apply_transform(T_link_mesh)
        metadata = {"urdf": str(urdf), "urdf_scale": scale.tolist()}
        if mass is not None:
            metadata["urdf_mass"] = mass
        return RawObject(key=key, mesh=mesh, origin=str(mesh_path), metadata=metadata)


def parse_urdf_visual(urdf: Path) -> tuple[Path, np.ndarray, np.ndarray, float | None]:
    """Mesh file, scale (3,), origin transform (4, 4) and mass of a URDF's first visual.

    Raises
    ------
    MeshLoadError
        The URDF is unreadable or has no visual mesh.
    """
    try:
        root = ET.parse(urdf).getroot()
    except (ET.ParseError, OSError) as exc:
        raise MeshLoadError(f"{urdf}: not a readable URDF ({exc})") from exc
    visual = root.find(".//visual")
    mesh_el = visual.find("geometry/mesh") if visual is not None else None
    if mesh_el is None or not mesh_el.get("filename"):
        raise MeshLoadError(f"{urdf}: the URDF has no visual <mesh filename=...>")
    scale = np.array([float(s) for s in mesh_el.get("scale", "1 1 1").split()])
    if scale.size == 1:
        scale = np.repeat(scale, 3)
    origin = visual.find("origin")
    xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()] if origin is not None else [0] * 3
    rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()] if origin is not None else [0] * 3
    T = np.eye(4)
    T[:3, :3] = _rpy_matrix(*rpy)
    T[:3, 3] = xyz
    mass_el = root.find(".//inertial/mass")
    mass = float(mass_el.get("value")) if mass_el is not None and mass_el.get("value") else None
    return (urdf.parent / mesh_el.get("filename")), scale, T, mass


def _rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )
