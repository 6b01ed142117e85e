"""dexnet: the Dexterity Network for robot grasping.

Layers (see DESIGN.md): :mod:`dexnet.geometry` (math), :mod:`dexnet.objects` (meshes, mass
properties, stable poses, object sources), with grippers, metrics, rendering, learning and
policies built on top.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("dexnet")
except PackageNotFoundError:  # running from a source tree that was not installed
    __version__ = "0.0.0+unknown"

from dexnet import (
    errors,
    geometry,
    grasps,
    grippers,
    objects,
    policy,
    quality,
    render,
    sampling,
)


def __getattr__(name: str):
    """Import :mod:`dexnet.learn` (and torch) only when it is first used."""
    if name in ("learn", "bench", "sim", "data", "serve"):
        import importlib

        return importlib.import_module(f"dexnet.{name}")
    raise AttributeError(f"module 'dexnet' has no attribute {name!r}")


__all__ = [
    "__version__",
    "errors",
    "geometry",
    "grasps",
    "grippers",
    "objects",
    "policy",
    "quality",
    "render",
    "sampling",
]
