"""Read triangle meshes from files, with clear errors for anything that is not one.

Any format trimesh reads works (obj, stl, ply, off, glb/gltf, ...). Scenes (glb, multi-object
obj) are flattened into one mesh with their node transforms applied.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import trimesh

from dexnet.errors import InvalidMeshError, MeshLoadError

__all__ = ["mesh_from_arrays", "read_mesh"]

log = logging.getLogger(__name__)


def read_mesh(path: str | Path, file_type: str | None = None) -> trimesh.Trimesh:
    """Read a triangle mesh from a file, without repairing or normalizing it.

    Parameters
    ----------
    path : str or Path
        Mesh file in any format trimesh reads.
    file_type : str, optional
        Override the format inferred from the extension (e.g. ``"obj"``).

    Returns
    -------
    trimesh.Trimesh
        The mesh in the file's own coordinates and units, ``process=False`` (vertices exactly
        as stored).

    Raises
    ------
    MeshLoadError
        The file is missing, empty, unreadable, or holds no triangles (e.g. a point cloud).
    InvalidMeshError
        The file holds triangles but some vertex coordinates are NaN or infinite.
    """
    path = Path(path)
    if not path.is_file():
        raise MeshLoadError(f"{path}: no such file")
    if path.stat().st_size == 0:
        raise MeshLoadError(f"{path}: the file is empty")
    try:
        loaded = trimesh.load(str(path), file_type=file_type, process=False)
    except Exception as exc:  # trimesh raises many types for unreadable input
        raise MeshLoadError(f"{path}: not a readable mesh ({type(exc).__name__}: {exc})") from exc
    mesh = _as_single_mesh(loaded, path)
    return mesh_from_arrays(mesh.vertices, mesh.faces, name=str(path))


def mesh_from_arrays(
    vertices: np.ndarray, faces: np.ndarray, name: str = "mesh"
) -> trimesh.Trimesh:
    """Build a mesh from vertex and face arrays after checking them.

    Parameters
    ----------
    vertices : (n, 3) float
        Vertex positions in any length unit.
    faces : (m, 3) int
        Triangles as vertex indices.
    name : str
        Used in error messages (a file path or an object key).

    Returns
    -------
    trimesh.Trimesh
        Unprocessed mesh with float64 vertices.

    Raises
    ------
    MeshLoadError
        No faces, wrong shapes or out-of-range indices.
    InvalidMeshError
        Non-finite vertex coordinates.
    """
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces)
    if faces.size == 0:
        raise MeshLoadError(
            f"{name}: holds {len(vertices)} points but no triangles (a point cloud?); "
            "dexnet needs a triangle mesh"
        )
    if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3:
        raise MeshLoadError(
            f"{name}: expected (n, 3) vertices and (m, 3) triangles, "
            f"got {vertices.shape} and {faces.shape}"
        )
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise MeshLoadError(f"{name}: face indices outside [0, {len(vertices)})")
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        raise InvalidMeshError(
            f"{name}: {int(bad.sum())} of {len(vertices)} vertices have NaN or infinite "
            f"coordinates (first at index {int(np.argmax(bad))}); fix the file or re-export it"
        )
    return trimesh.Trimesh(vertices=vertices, faces=faces.astype(np.int64), process=False)


def _as_single_mesh(loaded: object, path: Path) -> trimesh.Trimesh:
    """Flatten what ``trimesh.load`` returned into one Trimesh, or explain why not."""
    if isinstance(loaded, trimesh.Trimesh):
        return loaded
    if isinstance(loaded, trimesh.Scene):
        meshes = [g for g in loaded.dump() if isinstance(g, trimesh.Trimesh) and len(g.faces)]
        if not meshes:
            kinds = sorted({type(g).__name__ for g in loaded.geometry.values()}) or ["nothing"]
            raise MeshLoadError(
                f"{path}: the file holds no triangles (found {', '.join(kinds)}); "
                "dexnet needs a triangle mesh"
            )
        if len(meshes) > 1:
            log.info("%s: concatenating %d meshes of the scene", path, len(meshes))
        return trimesh.util.concatenate(meshes)
    if isinstance(loaded, trimesh.PointCloud):
        raise MeshLoadError(
            f"{path}: holds {len(loaded.vertices)} points but no triangles (a point cloud); "
            "dexnet needs a triangle mesh"
        )
    raise MeshLoadError(f"{path}: not a triangle mesh (trimesh read a {type(loaded).__name__})")
