"""Find object sources by name and objects by key.

Source names: ``builtin`` (procedural, no download), ``procedural`` (12,000 more from the
built-in generators, for prior databases), ``pybullet`` (pybullet_data), or a path to a folder
of meshes. Keys are ``"<source>/<object>"``; a path to a single mesh file also works
wherever a key does.
"""

from __future__ import annotations

from pathlib import Path

from dexnet.config import ObjectConfig, update_config
from dexnet.errors import UnknownNameError
from dexnet.objects.graspable import GraspableObject, make_object
from dexnet.objects.loading import read_mesh
from dexnet.objects.sources.base import ObjectSource, RawObject

__all__ = [
    "BuiltinSource",
    "ProceduralSource",
    "get_source",
    "list_keys",
    "load",
    "read_raw",
    "source_names",
]


class BuiltinSource(ObjectSource):
    """The procedural built-in objects (``builtin/<family>-<NN>``), in meters."""

    name = "builtin"

    def keys(self) -> list[str]:
        """All built-in keys, sorted."""
        from dexnet.objects.sources.builtin import builtin_names

        return [f"{self.name}/{n}" for n in builtin_names()]

    def read(self, key: str) -> RawObject:
        """Generate one built-in mesh."""
        from dexnet.objects.sources.builtin import builtin_description, make_builtin

        name = self._check_key(key)
        return RawObject(key=key, mesh=make_builtin(name), origin=builtin_description(name))


class ProceduralSource(ObjectSource):
    """12,000 procedural objects (``procedural/<family>-<NNNNN>``) for large prior databases."""

    name = "procedural"

    def keys(self) -> list[str]:
        """All procedural keys, sorted."""
        from dexnet.objects.sources.procedural import procedural_names

        return [f"{self.name}/{n}" for n in procedural_names()]

    def __contains__(self, key: str) -> bool:
        from dexnet.objects.sources.procedural import _parse

        if not str(key).startswith(f"{self.name}/"):
            return False
        try:
            _parse(str(key)[len(self.name) + 1 :])
        except UnknownNameError:
            return False
        return True

    def read(self, key: str) -> RawObject:
        """Generate one procedural mesh."""
        from dexnet.objects.sources.procedural import make_procedural

        name = self._check_key(key)
        mesh, description = make_procedural(name)
        return RawObject(key=key, mesh=mesh, origin=description)


def _pybullet() -> ObjectSource:
    from dexnet.objects.sources.pybullet import PybulletDataSource

    return PybulletDataSource()


_SOURCES = {"builtin": BuiltinSource, "procedural": ProceduralSource, "pybullet": _pybullet}
_CACHE: dict[str, ObjectSource] = {}


def source_names() -> list[str]:
    """Names of the registered sources (a folder path is accepted as well)."""
    return list(_SOURCES)


def get_source(spec: str | Path) -> ObjectSource:
    """Source named ``spec`` (``builtin``, ``pybullet``) or the folder at path ``spec``.

    Raises
    ------
    UnknownNameError
        Neither a registered source nor an existing folder.
    """
    spec = str(spec)
    if spec in _SOURCES:
        if spec not in _CACHE:
            _CACHE[spec] = _SOURCES[spec]()
        return _CACHE[spec]
    if Path(spec).is_dir():
        from dexnet.objects.sources.folder import FolderSource

        return FolderSource(spec)
    raise UnknownNameError(
        f"unknown object source {spec!r}: use one of {', '.join(_SOURCES)} or a folder path"
    )


def list_keys(spec: str | Path = "builtin") -> list[str]:
    """Keys of every object in a source."""
    return get_source(spec).keys()


def read_raw(key_or_path: str | Path) -> RawObject:
    """Raw mesh for a key of a registered source or a path to a mesh file.

    Raises
    ------
    UnknownNameError
        Not a file and not a key of a registered source.
    """
    text = str(key_or_path)
    path = Path(text)
    if path.is_file():
        return RawObject(key=path.stem, mesh=read_mesh(path), origin=str(path))
    prefix = text.split("/", 1)[0]
    if prefix in _SOURCES and "/" in text:
        return get_source(prefix).read(text)
    raise UnknownNameError(
        f"{text!r} is neither a mesh file nor an object key; keys look like "
        f"'builtin/box-00' or 'pybullet/random_urdfs/000' (sources: {', '.join(_SOURCES)}); "
        "run `dexnet objects list` to see them"
    )


def load(
    key_or_path: str | Path, config: ObjectConfig | None = None, *, scale: float | None = None
) -> GraspableObject:
    """Load one object by key (``builtin/box-00``) or mesh file path; repaired, normalized.

    Parameters
    ----------
    key_or_path : str or Path
        Object key of a registered source, or a path to any mesh file trimesh reads.
    config : ObjectConfig, optional
        Normalization settings (defaults: thesis values, true size kept).
    scale : float, optional
        Units factor to meters (e.g. 0.001 for a millimeter file); overrides ``config.scale``.

    Returns
    -------
    GraspableObject
    """
    config = config or ObjectConfig()
    if scale is not None:
        config = update_config(config, {"scale": scale})
    raw = read_raw(key_or_path)
    return make_object(raw.mesh, raw.key, config, source=raw.origin, metadata=raw.metadata)
