"""The interface every object source implements, and the mesh it hands over."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterator
from dataclasses import dataclass, field

import trimesh

from dexnet.config import ObjectConfig
from dexnet.errors import UnknownNameError
from dexnet.objects.graspable import GraspableObject, make_object

__all__ = ["ObjectSource", "RawObject"]


@dataclass(frozen=True)
class RawObject:
    """A mesh as a source provides it, before repair and normalization.

    Attributes
    ----------
    key : str
        Stable object key, ``"<source>/<name>"``.
    mesh : trimesh.Trimesh
        Surface in meters (a source applies its own known scale, e.g. a URDF's).
    origin : str
        Provenance: file path or generator description.
    metadata : dict
        Extra facts from the source (URDF mass, description, ...).
    """

    key: str
    mesh: trimesh.Trimesh
    origin: str
    metadata: dict = field(default_factory=dict)


class ObjectSource(ABC):
    """A named collection of objects with stable keys ``"<name>/<object>"``."""

    #: Prefix of every key of this source.
    name: str

    @abstractmethod
    def keys(self) -> list[str]:
        """All object keys, sorted."""

    @abstractmethod
    def read(self, key: str) -> RawObject:
        """The raw mesh of one object (meters)."""

    def __contains__(self, key: str) -> bool:
        return key in set(self.keys())

    def __len__(self) -> int:
        return len(self.keys())

    def load(self, key: str, config: ObjectConfig | None = None) -> GraspableObject:
        """Read, repair and normalize one object.

        Parameters
        ----------
        key : str
            Object key of this source, ``"<source>/<name>"``.
        config : ObjectConfig, optional
            Repair, normalization and mass settings; None uses the defaults.

        Returns
        -------
        GraspableObject
            The normalized object: mesh in meters, in its principal (object) frame.

        Raises
        ------
        UnknownNameError
            If ``key`` is not a key of this source.
        UnitsError, InvalidMeshError
            As raised by :func:`~dexnet.objects.graspable.make_object`.
        """
        raw = self.read(key)
        return make_object(raw.mesh, raw.key, config, source=raw.origin, metadata=raw.metadata)

    def iter_objects(
        self, keys: list[str] | None = None, config: ObjectConfig | None = None
    ) -> Iterator[GraspableObject]:
        """Load objects one by one (all of them by default).

        Parameters
        ----------
        keys : list of str, optional
            Object keys of this source, loaded in this order; None loads every key of
            :meth:`keys`.
        config : ObjectConfig, optional
            Settings passed to :meth:`load` for every object.

        Yields
        ------
        GraspableObject
            One normalized object per key, as from :meth:`load`.
        """
        for key in keys if keys is not None else self.keys():
            yield self.load(key, config)

    def _check_key(self, key: str) -> str:
        """Return the part of ``key`` after the source prefix, or raise with a hint."""
        prefix = self.name + "/"
        if not key.startswith(prefix) or key not in self:
            sample = ", ".join(self.keys()[:3])
            raise UnknownNameError(
                f"unknown object {key!r} in source {self.name!r} ({len(self)} objects, "
                f"e.g. {sample}); run `dexnet objects list --source {self.name}`"
            )
        return key[len(prefix) :]
