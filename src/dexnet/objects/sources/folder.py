"""Any folder of mesh files as an object source.

Keys are ``"<folder name>/<path relative to the folder, without extension>"``, so they do not
depend on where the folder lives. Files are found recursively by extension.
"""

from __future__ import annotations

import functools
from pathlib import Path

from dexnet.errors import DexnetError
from dexnet.objects.loading import read_mesh
from dexnet.objects.sources.base import ObjectSource, RawObject

__all__ = ["MESH_EXTENSIONS", "FolderSource"]

#: File extensions read as meshes (lower case).
MESH_EXTENSIONS = (".obj", ".stl", ".ply", ".off", ".glb", ".gltf", ".dae", ".3mf")


class FolderSource(ObjectSource):
    """Object source over every mesh file under a folder."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise DexnetError(f"{self.folder}: not a folder of meshes")
        self.name = self.folder.resolve().name

    @functools.cached_property
    def _files(self) -> dict[str, Path]:
        files = sorted(
            p for p in self.folder.rglob("*") if p.is_file() and p.suffix.lower() in MESH_EXTENSIONS
        )
        found: dict[str, Path] = {}
        for path in files:
            key = f"{self.name}/{path.relative_to(self.folder).with_suffix('').as_posix()}"
            if key in found:  # same stem, two formats: keep both, the key shows the format
                key = f"{key}{path.suffix.lower()}"
            found[key] = path
        return found

    def keys(self) -> list[str]:
        """All keys, sorted by path."""
        return list(self._files)

    def __contains__(self, key: str) -> bool:
        return key in self._files

    def read(self, key: str) -> RawObject:
        """Read one mesh file (its own units; the unit check happens in normalization)."""
        self._check_key(key)
        path = self._files[key]
        return RawObject(key=key, mesh=read_mesh(path), origin=str(path))
