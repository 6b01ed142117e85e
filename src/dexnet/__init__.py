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
