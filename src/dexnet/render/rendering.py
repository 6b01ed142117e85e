"""Render depth images and segmentation masks of scenes.

>>> depth, mask = dexnet.render.render(scene, camera)            # float32 m, uint16 labels
>>> depth, mask = dexnet.render.render([(mesh, T_world_mesh)], camera, table=False)

Depth is camera-frame z in meters at each pixel center, 0 where nothing is hit (the camera
looks past the scene, or away from it: an all-zero image is the explicit "nothing visible"
answer). Labels follow :mod:`dexnet.render.scene` (0 none, 1 table, 2 bin, 3 + i object i);
a pixel has label 0 exactly when its depth is 0.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import trimesh
from numpy.typing import ArrayLike, NDArray

from dexnet.errors import SceneError
from dexnet.render.backends import get_backend
from dexnet.render.camera import Camera
from dexnet.render.scene import Scene

__all__ = ["depth", "render"]

SceneLike = Scene | Sequence[tuple[trimesh.Trimesh, ArrayLike]]


def _as_scene(scene: SceneLike, table: bool | None) -> Scene:
    if isinstance(scene, Scene):
        if table is not None and table != scene.table:
            raise SceneError(
                f"table={table} conflicts with the Scene's table={scene.table}; set it on the Scene"
            )
        return scene
    return Scene.from_meshes(list(scene), table=True if table is None else table)


def render(
    scene: SceneLike, camera: Camera, *, table: bool | None = None, backend: str = "auto"
) -> tuple[NDArray[np.float32], NDArray[np.uint16]]:
    """Depth image and segmentation labels of a scene.

    Parameters
    ----------
    scene : Scene or sequence of (trimesh.Trimesh, (4, 4) float)
        A :class:`~dexnet.render.Scene`, or meshes with their poses ``T_world_mesh``
        (labelled 3, 4, ... in order).
    camera : Camera
        Intrinsics and ``T_camera_world``.
    table : bool, optional
        For a mesh list: add the table plane z = 0 (default True). For a Scene leave None.
    backend : str
        ``"auto"`` (default: EGL, then OSMesa, then the ray caster), ``"egl"``,
        ``"osmesa"``, ``"opengl"`` (EGL or OSMesa) or ``"raycast"``; see
        :mod:`dexnet.render.backends`.

    Returns
    -------
    depth : (height, width) float32
        Meters; 0 where nothing is hit.
    mask : (height, width) uint16
        Segmentation labels.

    Raises
    ------
    SceneError
        Empty scene or invalid meshes/poses.
    BackendUnavailableError
        The backend's libraries are not installed (the message says what to install).
    """
    if not isinstance(camera, Camera):
        raise TypeError(f"camera must be a dexnet.render.Camera, got {type(camera).__name__}")
    items = _as_scene(scene, table).render_items()
    return get_backend(backend).render(items, camera)


def depth(
    scene: SceneLike, camera: Camera, *, table: bool | None = None, backend: str = "auto"
) -> NDArray[np.float32]:
    """Depth image only, (height, width) float32 meters; see :func:`render`.

    Parameters
    ----------
    scene : Scene or sequence of (trimesh.Trimesh, (4, 4) float)
        A :class:`~dexnet.render.Scene`, or meshes (meters, own frames) with their poses
        ``T_world_mesh``.
    camera : Camera
        Intrinsics and ``T_camera_world``.
    table : bool, optional
        For a mesh list: add the table plane z = 0 (default True). For a Scene leave None.
    backend : str
        Render backend name, ``"auto"`` by default (see :func:`render`).

    Returns
    -------
    (height, width) float32
        Camera-frame z of the nearest surface at each pixel center, meters; 0 where nothing
        is hit.

    Raises
    ------
    SceneError
        Empty scene or invalid meshes/poses.
    BackendUnavailableError
        The backend's libraries are not installed (the message says what to install).
    """
    return render(scene, camera, table=table, backend=backend)[0]
