"""Object sources: procedural built-ins, pybullet_data objects and folders of meshes."""

from __future__ import annotations

from dexnet.objects.sources.base import ObjectSource, RawObject
from dexnet.objects.sources.registry import (
    BuiltinSource,
    get_source,
    list_keys,
    load,
    read_raw,
    source_names,
)

__all__ = [
    "BuiltinSource",
    "ObjectSource",
    "RawObject",
    "get_source",
    "list_keys",
    "load",
    "read_raw",
    "source_names",
]
