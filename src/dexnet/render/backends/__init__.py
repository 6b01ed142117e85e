"""Render backends: a registry of lazily imported renderers of depth and labels.

``egl`` and ``osmesa`` rasterize with OpenGL 3.3 (Mesa's CPU llvmpipe) on an offscreen
context of that platform and write the camera-frame depth of every fragment to a float32
target: fast and exact to float32 round-off at pixel centers; ``opengl`` is whichever of the
two works. ``raycast`` casts one ray per pixel center with Embree (trimesh + embreex) and
evaluates the hit triangle's plane in float64: slow, exact, the reference in tests. They
return the same images up to triangle-edge ties.

``auto`` (the default everywhere) is the first of ``egl``, ``osmesa``, ``raycast`` that can
be created in this process; the choice is logged once (``dexnet.render`` logger, INFO) with
the reason each skipped one was skipped.

Every backend implements :class:`Backend`. Look one up with :func:`get_backend`; add one
with :func:`register_backend`.
"""

from __future__ import annotations

import importlib
import logging
from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np
import trimesh
from numpy.typing import NDArray

from dexnet.errors import BackendUnavailableError, ConfigError, UnknownNameError

__all__ = [
    "AUTO_ORDER",
    "Backend",
    "RenderItem",
    "backend_names",
    "get_backend",
    "register_backend",
    "resolve_backend",
    "unregister_backend",
]

log = logging.getLogger("dexnet.render")

#: ``(mesh, T_world_mesh, label)``: one thing to draw.
RenderItem = tuple[trimesh.Trimesh, NDArray[np.float64], int]

_REGISTRY: dict[str, str] = {
    "egl": "dexnet.render.backends.opengl:EGLBackend",
    "osmesa": "dexnet.render.backends.opengl:OSMesaBackend",
    "opengl": "dexnet.render.backends.opengl:OpenGLBackend",
    "raycast": "dexnet.render.backends.raycast:RaycastBackend",
}
_INSTANCES: dict[str, Backend] = {}
_UNAVAILABLE: dict[str, BackendUnavailableError] = {}

#: What ``auto`` tries, in order: EGL needs no extra system package on a Linux image with
#: Mesa, OSMesa needs ``libosmesa6``, the ray caster is exact but ~100x slower.
AUTO_ORDER = ("egl", "osmesa", "raycast")
_auto: str | None = None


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
            Meshes in their own frames (meters), their poses ``T_world_mesh`` and labels
            (1..65535).
        camera : dexnet.render.Camera
            Intrinsics (image size, pixels) and ``T_camera_world``.

        Returns
        -------
        depth : (height, width) float32
            Camera-frame z of the nearest surface at each pixel center, meters; 0 = nothing.
        labels : (height, width) uint16
            Label of the nearest surface; 0 where nothing is hit.
        """


def register_backend(name: str, target: str) -> None:
    """Register ``"package.module:ClassName"`` (a :class:`Backend`) under ``name``.

    The module is imported and the class instantiated only when :func:`get_backend` first
    asks for ``name``. Registering an existing name replaces it and drops its instance.

    Parameters
    ----------
    name : str
        Name to pass to :func:`get_backend` (and ``backend=`` of :func:`dexnet.render.render`).
    target : str
        ``"package.module:ClassName"`` of a :class:`Backend` subclass whose constructor takes
        no arguments and raises :class:`~dexnet.errors.BackendUnavailableError` when its
        libraries are missing.

    Raises
    ------
    ConfigError
        If ``name`` is ``"auto"`` (reserved for the automatic choice).
    """
    if name == "auto":
        raise ConfigError("'auto' is reserved: it picks one of the registered backends")
    _REGISTRY[name] = target
    _INSTANCES.pop(name, None)
    _UNAVAILABLE.pop(name, None)


def unregister_backend(name: str) -> None:
    """Remove backend ``name`` and its instance (for plug-ins and tests).

    Raises
    ------
    UnknownNameError
        If no backend has that name.
    """
    if name not in _REGISTRY:
        raise UnknownNameError(
            f"unknown render backend {name!r}; known backends: {', '.join(backend_names())}"
        )
    del _REGISTRY[name]
    _INSTANCES.pop(name, None)
    _UNAVAILABLE.pop(name, None)


def backend_names() -> list[str]:
    """Names that :func:`get_backend` accepts: ``auto`` and the registered backends."""
    return ["auto", *sorted(_REGISTRY)]


def resolve_backend(name: str = "auto") -> str:
    """The registered backend that ``name`` stands for (``auto`` → the first that works).

    Raises
    ------
    UnknownNameError
        If no backend has that name.
    BackendUnavailableError
        If ``name`` is ``auto`` and no backend can be created (every reason is given).
    """
    global _auto
    if name != "auto":
        if name not in _REGISTRY:
            raise UnknownNameError(
                f"unknown render backend {name!r}; known backends: {', '.join(backend_names())}"
            )
        return name
    if _auto is None:
        skipped = []
        for candidate in AUTO_ORDER:
            try:
                backend = get_backend(candidate)
            except BackendUnavailableError as error:
                skipped.append(f"{candidate} skipped: {error}")
                continue
            _auto = candidate
            description = getattr(backend, "description", candidate)
            log.info("render backend: %s (%s)%s", candidate, description,
                     "".join(f"; {reason}" for reason in skipped))  # fmt: skip
            break
        else:
            raise BackendUnavailableError(
                "no render backend works in this process: " + "; ".join(skipped)
            )
    return _auto


def get_backend(name: str = "auto") -> Backend:
    """The process-wide instance of backend ``name``, created (and imported) on first use.

    A backend that could not be created raises the same error again on later calls, without
    retrying.

    Raises
    ------
    UnknownNameError
        If no backend has that name (the message lists the known ones).
    BackendUnavailableError
        If the backend's libraries are missing (the message says what to install).
    """
    name = resolve_backend(name)
    if name in _UNAVAILABLE:
        raise _UNAVAILABLE[name]
    if name not in _INSTANCES:
        module_name, class_name = _REGISTRY[name].split(":")
        try:
            backend = getattr(importlib.import_module(module_name), class_name)()
        except BackendUnavailableError as error:
            _UNAVAILABLE[name] = error
            raise
        _INSTANCES[name] = backend
    return _INSTANCES[name]
