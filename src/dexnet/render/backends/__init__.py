"""Render backends: a registry of lazily imported renderers of depth and labels.

``opengl`` (default) rasterizes with OpenGL 3.3 on OSMesa (CPU, llvmpipe) and writes the
camera-frame depth of every fragment to a float32 target: fast and exact to float32
round-off at pixel centers. ``raycast`` casts one ray per pixel center with Embree
(trimesh + embreex) and evaluates the hit triangle's plane in float64: slow, exact, used as
the reference in tests. Both return the same images up to triangle-edge ties.

Every backend implements :class:`Backend`. Look one up with :func:`get_backend`; add one
with :func:`register_backend`.
"""

from __future__ import annotations

import importlib
from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
import trimesh
from numpy.typing import NDArray

from dexnet.errors import UnknownNameError

__all__ = ["Backend", "RenderItem", "backend_names", "get_backend", "register_backend"]

#: ``(mesh, T_world_mesh, label)``: one thing to draw.
RenderItem = tuple[trimesh.Trimesh, NDArray[np.float64], int]

_REGISTRY: dict[str, str] = {
    "opengl": "dexnet.render.backends.opengl:OpenGLBackend",
    "raycast": "dexnet.render.backends.raycast:RaycastBackend",
}
_INSTANCES: dict[str, Backend] = {}


class Backend(ABC):
    """Renders depth and per-pixel labels of meshes seen by a camera."""

    name: str = ""

    @abstractmethod
    def render(
        self, items: Sequence[RenderItem], camera
    ) -> tuple[NDArray[np.float32], NDArray[np.uint16]]:
        """Render ``items`` with ``camera``.

        Parameters
        ----------
        items : sequence of (trimesh.Trimesh, (4, 4) float, int)
            Meshes in their own frames, their poses ``T_world_mesh`` and labels (1..65535).
        camera : dexnet.render.Camera

        Returns
        -------
        depth : (height, width) float32
            Camera-frame z of the nearest surface at each pixel center, meters; 0 = nothing.
        labels : (height, width) uint16
            Label of the nearest surface; 0 where nothing is hit.
        """


def register_backend(name: str, target: str) -> None:
    """Register ``"package.module:ClassName"`` (a :class:`Backend`) under ``name``."""
    _REGISTRY[name] = target
    _INSTANCES.pop(name, None)


def backend_names() -> list[str]:
    """Names of the registered backends."""
    return sorted(_REGISTRY)


def get_backend(name: str = "opengl") -> Backend:
    """The process-wide instance of backend ``name``, created (and imported) on first use.

    Raises
    ------
    UnknownNameError
        If no backend has that name (the message lists the known ones).
    BackendUnavailableError
        If the backend's libraries are missing (the message says what to install).
    """
    if name not in _REGISTRY:
        raise UnknownNameError(
            f"unknown render backend {name!r}; known backends: {', '.join(backend_names())}"
        )
    if name not in _INSTANCES:
        module_name, class_name = _REGISTRY[name].split(":")
        backend = getattr(importlib.import_module(module_name), class_name)()
        _INSTANCES[name] = backend
    return _INSTANCES[name]
