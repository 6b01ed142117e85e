"""dexnet: the Dexterity Network for robot grasping.

Layers (see DESIGN.md): :mod:`dexnet.geometry` (math), :mod:`dexnet.objects` (meshes, mass
properties, stable poses, object sources), with grippers, metrics, rendering, learning and
policies built on top.

``import dexnet`` imports none of them: each subpackage is imported when first used as an
attribute (``dexnet.objects.load(...)``), so a command line call or a script that needs one
layer does not pay for trimesh, scipy, torch or MuJoCo.
"""

from __future__ import annotations

import importlib

#: Subpackages and modules reachable as ``dexnet.<name>``, imported on first access.
_SUBMODULES = (
    "bench",
    "config",
    "constants",
    "contacts",
    "data",
    "rollouts",
    "errors",
    "geometry",
    "grasps",
    "grippers",
    "learn",
    "metrics",
    "objects",
    "policy",
    "quality",
    "render",
    "sampling",
    "serve",
    "shipped_models",
    "sim",
    "viz",
)


def _version() -> str:
    """The installed distribution's version (importlib.metadata costs ~50 ms, so on demand)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("dexnet")
    except PackageNotFoundError:  # running from a source tree that was not installed
        return "0.0.0+unknown"


def __getattr__(name: str):
    """``__version__`` and the subpackages ``dexnet.<name>``, computed or imported on first use."""
    if name == "__version__":
        globals()["__version__"] = value = _version()
        return value
    if not name.startswith("__"):  # any submodule, e.g. dexnet.objects or dexnet.cli
        try:
            return importlib.import_module(f"dexnet.{name}")
        except ModuleNotFoundError as error:
            if error.name != f"dexnet.{name}":
                raise
    raise AttributeError(f"module 'dexnet' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SUBMODULES) | {"__version__"})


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
